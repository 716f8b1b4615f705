# The grid-search service as real processes: coordinator, workers and `swarmgrid run` on
# loopback TCP and ipc:// sockets, with faults injected.
add_executable(service_test service_test.cpp)
target_link_libraries(service_test PRIVATE swarmgrid_store swarmgrid_spec swarmgrid_test_support GTest::gtest_main)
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
