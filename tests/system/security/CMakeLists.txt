# Authentication (CURVE) and hostile peers against a live coordinator: ctest -L security.

add_executable(security_test security_test.cpp hostile_test.cpp)
target_link_libraries(security_test PRIVATE swarmgrid_proto swarmgrid_test_support
                                            cppzmq GTest::gtest_main)
gtest_discover_tests(security_test PROPERTIES LABELS security TIMEOUT 300)
