# The grid-search service as real processes: coordinator, workers and `swarmgrid run` on
# loopback TCP and ipc:// sockets, with faults injected.
add_executable(service_test service_test.cpp)
target_link_libraries(service_test PRIVATE swarmgrid_store swarmgrid_spec swarmgrid_test_support GTest::gtest_main)
gtest_discover_tests(service_test PROPERTIES LABELS service TIMEOUT 300)

