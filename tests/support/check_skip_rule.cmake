# The probe (a test that always skips) fails under CI=true, naming the rule, and passes without.
#   cmake -DPROBE=build/tests/support/skip_probe_test -P check_skip_rule.cmake
cmake_minimum_required(VERSION 3.25)
execute_process(COMMAND ${CMAKE_COMMAND} -E env CI=true ${PROBE}
                RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(code EQUAL 0 OR NOT out MATCHES "under CI=true a skip fails")
  message(FATAL_ERROR "under CI=true the skipping probe exited ${code}:\n${out}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=CI ${PROBE}
                RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(NOT code EQUAL 0 OR NOT out MATCHES "SKIPPED")
  message(FATAL_ERROR "without CI the skipping probe exited ${code}:\n${out}")
endif()
message(STATUS "a skip fails under CI=true and passes outside CI")
