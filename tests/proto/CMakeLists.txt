# The wire codec: round trips and the decoder's refusals.
add_executable(proto_codec_test proto_codec_test.cpp)
target_link_libraries(proto_codec_test PRIVATE swarmgrid_proto GTest::gtest_main)
gtest_discover_tests(proto_codec_test PROPERTIES LABELS proto)
