# Configures and builds the fuzz tree (tests/fuzz) with clang, then runs each libFuzzer target
# on a copy of its seed corpus for SECONDS seconds. Fails on any crash, leak, sanitizer report
# or build error. Invoked by the ctest test faults_fuzz_bounded:
#   cmake -DSOURCE=tests/fuzz -DBINARY=build/fuzz-tree -DCXX=clang++ -DSECONDS=45 -P run_fuzz.cmake
foreach(var SOURCE BINARY CXX SECONDS)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "run_fuzz.cmake needs -D${var}=...")
  endif()
endforeach()

execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE} -B ${BINARY} -DCMAKE_CXX_COMPILER=${CXX}
                        -DCMAKE_BUILD_TYPE=RelWithDebInfo
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring the fuzz tree failed")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${BINARY} -j2 RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "building the fuzz targets failed")
endif()

set(failed "")
foreach(target wire_decode spec_parse scenario_parse)
  # A scratch copy: new inputs found in CI do not end up in the source tree.
  set(corpus ${BINARY}/corpus-run/${target})
  file(REMOVE_RECURSE ${corpus})
  file(COPY ${SOURCE}/corpus/${target}/ DESTINATION ${corpus})
  set(artifacts ${BINARY}/artifacts/${target}/)
  file(MAKE_DIRECTORY ${artifacts})
  message(STATUS "fuzzing ${target} for ${SECONDS} s")
  execute_process(COMMAND ${BINARY}/fuzz_${target} ${corpus} -max_total_time=${SECONDS}
                          -max_len=4096 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
                          -artifact_prefix=${artifacts}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  string(REGEX MATCH "stat::number_of_executed_units: *[0-9]+" execs "${out}")
  message(STATUS "${target}: exit ${rc}, ${execs}")
  if(NOT rc EQUAL 0)
    string(LENGTH "${out}" n)
    math(EXPR from "${n} - 6000")
    if(from LESS 0)
      set(from 0)
    endif()
    string(SUBSTRING "${out}" ${from} -1 tail)
    message("${tail}")
    list(APPEND failed ${target})
  endif()
endforeach()
if(failed)
  message(FATAL_ERROR "fuzz targets crashed: ${failed} (reproducers in ${BINARY}/artifacts)")
endif()
