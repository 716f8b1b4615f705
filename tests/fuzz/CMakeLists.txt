# A second build tree of just the libFuzzer targets: clang with
# -fsanitize=fuzzer,address,undefined over the production decoder and parsers. Configure it
# on its own, never from the main tree:
#   cmake -S tests/fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo
#   cmake --build build-fuzz -j2
#   build-fuzz/fuzz_wire_decode tests/fuzz/corpus/wire_decode -max_total_time=60
# tests/system/faults runs that for a bounded time as the ctest test faults_fuzz_bounded (labels
# faults and fuzz).
cmake_minimum_required(VERSION 3.25)
project(swarmgrid_fuzz LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()

get_filename_component(SWARMGRID_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(cppzmq REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# Same determinism flags as the product; the sanitizers make any UB a crash.
set(FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer -ffp-contract=off -fno-fast-math)

# The production sources the targets reach (no copies: the files of the main tree).
add_library(fuzz_under_test STATIC
  ${SWARMGRID_ROOT}/proto/codec.cpp
  ${SWARMGRID_ROOT}/proto/wire.cpp
  ${SWARMGRID_ROOT}/common/decimal.cpp
  ${SWARMGRID_ROOT}/common/text.cpp
  ${SWARMGRID_ROOT}/search/jobs.cpp
  ${SWARMGRID_ROOT}/search/json_input.cpp
  ${SWARMGRID_ROOT}/search/method_spec.cpp
  ${SWARMGRID_ROOT}/search/presets.cpp
  ${SWARMGRID_ROOT}/search/scenario_json.cpp
  ${SWARMGRID_ROOT}/search/spec.cpp
  ${SWARMGRID_ROOT}/search/grid_spec.cpp
  ${SWARMGRID_ROOT}/search/spec_parse.cpp
  ${SWARMGRID_ROOT}/search/spec_reader.cpp
  ${SWARMGRID_ROOT}/search/spec_writer.cpp
  ${SWARMGRID_ROOT}/sim/scenario.cpp
  # method_spec.cpp checks a method search's method by building its strategy.
  ${SWARMGRID_ROOT}/strategy/cmaes.cpp
  ${SWARMGRID_ROOT}/strategy/factory.cpp
  ${SWARMGRID_ROOT}/strategy/internal.cpp
  ${SWARMGRID_ROOT}/strategy/race.cpp
  ${SWARMGRID_ROOT}/strategy/random_search.cpp
  ${SWARMGRID_ROOT}/strategy/stats.cpp
  ${SWARMGRID_ROOT}/strategy/strategy.cpp)
target_include_directories(fuzz_under_test PUBLIC ${SWARMGRID_ROOT})
target_compile_options(fuzz_under_test PUBLIC ${FUZZ_FLAGS})
target_link_libraries(fuzz_under_test PUBLIC nlohmann_json::nlohmann_json cppzmq Eigen3::Eigen)

foreach(target wire_decode spec_parse scenario_parse)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE fuzz_under_test)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
