# `swarmgrid report` and `swarmgrid render`: the library on databases built in the test, and the
# commands as real processes. Nothing binary is committed: every database and image is made in a
# temp directory.
add_executable(report_test report_test.cpp)
target_link_libraries(report_test PRIVATE swarmgrid_report swarmgrid_render swarmgrid_analysis
                                          swarmgrid_store swarmgrid_test_support SQLite::SQLite3
                                          PkgConfig::CAIRO GTest::gtest_main)
gtest_discover_tests(report_test PROPERTIES LABELS report)

# The README's report command on copies of the committed databases (docs/results).
add_executable(published_report_test published_report_test.cpp)
target_link_libraries(published_report_test PRIVATE swarmgrid_test_support GTest::gtest_main)
gtest_discover_tests(published_report_test PROPERTIES LABELS report TIMEOUT 600)

# The verdict rules of report.md, each flipped at its documented threshold on synthetic stores,
# and the heatmap's values against SQL ln(avg(cost)).
add_executable(verdict_test verdict_test.cpp)
target_link_libraries(verdict_test PRIVATE swarmgrid_report swarmgrid_analysis swarmgrid_store
                                           swarmgrid_test_support GTest::gtest_main)
gtest_discover_tests(verdict_test PROPERTIES LABELS report)

# The committed confirmation and generalisation CSVs of docs/results/controller-6d against SQL
# on the committed databases, independently of analysis/.
add_executable(published_comparison_csv_test published_comparison_csv_test.cpp)
target_link_libraries(published_comparison_csv_test PRIVATE swarmgrid_test_support GTest::gtest_main)
gtest_discover_tests(published_comparison_csv_test PROPERTIES LABELS report)
