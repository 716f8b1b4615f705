# The SQLite store, checked against the file read with plain SQL (tests/support/sql.h).
add_executable(store_test store_test.cpp)
target_link_libraries(store_test PRIVATE swarmgrid_store swarmgrid_test_support SQLite::SQLite3
                                         GTest::gtest_main)
gtest_discover_tests(store_test PROPERTIES LABELS store)

# A method search's candidates, jobs and strategy states.
add_executable(method_store_test method_store_test.cpp)
target_link_libraries(method_store_test PRIVATE swarmgrid_store swarmgrid_test_support SQLite::SQLite3
                                                GTest::gtest_main)
gtest_discover_tests(method_store_test PROPERTIES LABELS store)
