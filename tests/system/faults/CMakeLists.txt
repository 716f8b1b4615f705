# Reliability: process faults, storage faults, the CLI's error table, and a bounded
# libFuzzer run of tests/fuzz in a second build tree. All labelled `faults`, the fuzz run also
# `fuzz`:  ctest --test-dir BUILD -L faults,  ctest --test-dir BUILD -L fuzz

# 1. A search of 300 jobs under SIGKILL/SIGSTOP of workers and SIGKILL of the coordinator,
# compared bit for bit with an undisturbed run. Three schedules.
add_executable(process_faults process_faults.cpp)
target_link_libraries(process_faults PRIVATE swarmgrid_test_support SQLite::SQLite3
                      nlohmann_json::nlohmann_json)
foreach(seed 1 2 3)
  add_test(NAME faults_process_schedule_${seed} COMMAND process_faults --seed ${seed})
  set_tests_properties(faults_process_schedule_${seed} PROPERTIES LABELS faults TIMEOUT 300)
endforeach()

# 2. Storage faults and 4. the CLI's user-facing errors.
add_executable(storage_faults_test storage_faults_test.cpp)
target_link_libraries(storage_faults_test PRIVATE swarmgrid_test_support SQLite::SQLite3 GTest::gtest_main)
gtest_discover_tests(storage_faults_test PROPERTIES LABELS faults TIMEOUT 300)

add_executable(cli_errors_test cli_errors_test.cpp)
target_link_libraries(cli_errors_test PRIVATE swarmgrid_test_support GTest::gtest_main)
gtest_discover_tests(cli_errors_test PROPERTIES LABELS faults TIMEOUT 120)

# 3. The fuzz targets: configure and build tests/fuzz with clang in a tree of its own, then run
# each target on its seed corpus for SWARMGRID_FUZZ_SECONDS; any crash fails the test.
set(SWARMGRID_FUZZ_SECONDS 45 CACHE STRING "Seconds of fuzzing per target in the ctest run")
# Under CI (CI=true, as .ci/run runs) the fuzz run must exist: deploy/setup.sh installs clang
# and libFuzzer, so a clang++ that is missing or cannot link a fuzzer fails the configure step
# loudly instead of dropping the test. Elsewhere the test is left out, with a message.
find_program(SWARMGRID_CLANGXX NAMES clang++ clang++-14)
set(fuzz_problem "")
if(NOT SWARMGRID_CLANGXX)
  set(fuzz_problem "clang++ not found")
else()
  set(probe_dir ${CMAKE_BINARY_DIR}/fuzz-probe)
  file(WRITE ${probe_dir}/probe.cpp
       "#include <cstddef>\n#include <cstdint>\nextern \"C\" int LLVMFuzzerTestOneInput(const "
       "uint8_t*, size_t) { return 0; }\n")
  execute_process(COMMAND ${SWARMGRID_CLANGXX} -fsanitize=fuzzer,address,undefined
                          ${probe_dir}/probe.cpp -o ${probe_dir}/probe
                  RESULT_VARIABLE probe_code ERROR_VARIABLE probe_error OUTPUT_QUIET)
  if(NOT probe_code EQUAL 0)
    string(STRIP "${probe_code} ${probe_error}" why)
    set(fuzz_problem "${SWARMGRID_CLANGXX} cannot link a libFuzzer target (${why})")
  endif()
endif()
if(fuzz_problem STREQUAL "")
  add_test(NAME faults_fuzz_bounded
           COMMAND ${CMAKE_COMMAND} -DSOURCE=${CMAKE_SOURCE_DIR}/tests/fuzz
                   -DBINARY=${CMAKE_BINARY_DIR}/fuzz-tree -DCXX=${SWARMGRID_CLANGXX}
                   -DSECONDS=${SWARMGRID_FUZZ_SECONDS} -P ${CMAKE_SOURCE_DIR}/tests/fuzz/run_fuzz.cmake)
  set_tests_properties(faults_fuzz_bounded PROPERTIES LABELS "faults;fuzz" TIMEOUT 900)
elseif("$ENV{CI}" STREQUAL "true")
  message(FATAL_ERROR "under CI the fuzz targets must be built and run, but ${fuzz_problem}; "
                      "deploy/setup.sh installs clang and libclang-rt-14-dev")
else()
  message(STATUS "${fuzz_problem}: the faults_fuzz_bounded test is not registered")
endif()
