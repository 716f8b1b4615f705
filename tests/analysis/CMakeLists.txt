# Cell statistics, job tables and the heatmap grid over stores filled in the test; the heatmap's
# text and PNG renderings (the PNG read back with cairo).
add_executable(query_test query_test.cpp)
target_link_libraries(query_test PRIVATE swarmgrid_analysis swarmgrid_render swarmgrid_store
                                         swarmgrid_test_support SQLite::SQLite3 PkgConfig::CAIRO
                                         GTest::gtest_main)
gtest_discover_tests(query_test PROPERTIES LABELS analysis)

# Controllers compared on the same seeds: pairing and the verdict rules at their thresholds.
add_executable(controllers_test controllers_test.cpp)
target_link_libraries(controllers_test PRIVATE swarmgrid_analysis GTest::gtest_main)
gtest_discover_tests(controllers_test PROPERTIES LABELS analysis)
