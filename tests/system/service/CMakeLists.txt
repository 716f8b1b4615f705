# The grid-search service as real processes: coordinator, workers and `swarmgrid run` on
# loopback TCP and ipc:// sockets, with faults injected.
add_executable(service_test service_test.cpp)
target_link_libraries(service_test PRIVATE swarmgrid_store swarmgrid_search swarmgrid_test_support GTest::gtest_main)
gtest_discover_tests(service_test PROPERTIES LABELS service TIMEOUT 300)


# The coordinator's door: fake workers with live leases send results, messages and names it
# must refuse (each refusal told, counted as an attempt, nothing stored).
add_executable(door_test door_test.cpp)
target_link_libraries(door_test PRIVATE swarmgrid_worker swarmgrid_proto swarmgrid_test_support
                                        GTest::gtest_main)
gtest_discover_tests(door_test PROPERTIES LABELS service TIMEOUT 300)

# What docs/service.md promises about endpoints, key files, --patience, --name and leaving.
add_executable(contract_test contract_test.cpp)
target_link_libraries(contract_test PRIVATE swarmgrid_test_support GTest::gtest_main)
gtest_discover_tests(contract_test PROPERTIES LABELS service TIMEOUT 300)

# A worker in Python written from docs/protocol.md (Debian's python3-zmq, deploy/setup.sh):
# results bit-identical to the built-in worker's, a coordinator restart survived through
# RECONNECT, errors reported. The interpreter is the first python3 that can import zmq; with
# none, the test is still registered and fails saying what to install.
set(SWARMGRID_ZMQ_PYTHON "")
foreach(candidate /usr/bin/python3 python3)
  find_program(_python NAMES ${candidate} NO_CACHE)
  if(_python AND NOT SWARMGRID_ZMQ_PYTHON)
    execute_process(COMMAND ${_python} -c "import zmq" RESULT_VARIABLE _no_zmq OUTPUT_QUIET
                    ERROR_QUIET)
    if(_no_zmq EQUAL 0)
      set(SWARMGRID_ZMQ_PYTHON ${_python})
    endif()
  endif()
  unset(_python)
endforeach()
if(NOT SWARMGRID_ZMQ_PYTHON)
  find_program(SWARMGRID_ZMQ_PYTHON python3 REQUIRED)
  message(WARNING "no python3 with the zmq module (python3-zmq): python_worker will fail")
endif()
add_test(NAME python_worker
         COMMAND ${SWARMGRID_ZMQ_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python_worker_test.py
                 $<TARGET_FILE:swarmgrid>)
set_tests_properties(python_worker PROPERTIES LABELS service TIMEOUT 300)
