# The scenario's JSON form (unit tests) and the `swarmgrid` executable run as a real process.
add_executable(scenario_json_test scenario_json_test.cpp)
target_link_libraries(scenario_json_test PRIVATE swarmgrid_common GTest::gtest_main)
gtest_discover_tests(scenario_json_test PROPERTIES LABELS cli)

# Runs the built binary; its path comes in as a compile definition.
add_executable(cli_test cli_test.cpp)
target_link_libraries(cli_test PRIVATE swarmgrid_common swarmgrid_proto swarmgrid_test_support
                                       GTest::gtest_main)
gtest_discover_tests(cli_test PROPERTIES LABELS cli)
