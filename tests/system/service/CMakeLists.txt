# The grid-search service as real processes: coordinator, workers and `swarmgrid run` on
# loopback TCP and ipc:// sockets, with faults injected (issue 3 "Tests").
add_executable(service_test service_test.cpp)
target_link_libraries(service_test PRIVATE swarmgrid_common swarmgrid_test_support GTest::gtest_main)
gtest_discover_tests(service_test PROPERTIES LABELS service TIMEOUT 300)

# The wire codec: round trips and the decoder's refusals (unit tests, same label).
add_executable(proto_codec_test proto_codec_test.cpp)
target_link_libraries(proto_codec_test PRIVATE swarmgrid_proto GTest::gtest_main)
gtest_discover_tests(proto_codec_test PROPERTIES LABELS service)
