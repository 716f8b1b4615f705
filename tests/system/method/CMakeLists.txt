# Method searches through the real binary: `swarmgrid run --spec` with a method, `query best`,
# and a coordinator killed with SIGKILL mid-search.
add_executable(method_search_test method_search_test.cpp)
target_link_libraries(method_search_test PRIVATE swarmgrid_test_support SQLite::SQLite3
                                                 nlohmann_json::nlohmann_json GTest::gtest_main)
gtest_discover_tests(method_search_test PROPERTIES LABELS service TIMEOUT 300)

# A method search's convergence: the store's read and the curve against SQL, the figure read
# back with cairo, and the report's method section.
add_executable(convergence_test convergence_test.cpp)
target_link_libraries(convergence_test PRIVATE swarmgrid_report swarmgrid_render swarmgrid_analysis
                                               swarmgrid_store swarmgrid_test_support
                                               SQLite::SQLite3 PkgConfig::CAIRO GTest::gtest_main)
gtest_discover_tests(convergence_test PROPERTIES LABELS service TIMEOUT 300)
