# The `swarmgrid` executable run as a real process: every command, its output and its errors.
# The binary's path comes in as a compile definition (tests/support).
add_executable(cli_test cli_test.cpp)
target_link_libraries(cli_test PRIVATE swarmgrid_search swarmgrid_proto swarmgrid_test_support
                                       GTest::gtest_main)
gtest_discover_tests(cli_test PROPERTIES LABELS cli)

# status, query, heatmap and retry on stores filled in the test (the heatmap PNG read back).
add_executable(commands_test commands_test.cpp)
target_link_libraries(commands_test PRIVATE swarmgrid_render swarmgrid_analysis swarmgrid_store
                                            swarmgrid_test_support PkgConfig::CAIRO
                                            GTest::gtest_main)
gtest_discover_tests(commands_test PROPERTIES LABELS cli)
