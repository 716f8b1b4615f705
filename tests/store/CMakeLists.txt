# The SQLite store, checked against the file read with plain SQL (tests/support/sql.h).
add_executable(store_test store_test.cpp)
target_link_libraries(store_test PRIVATE swarmgrid_store swarmgrid_test_support SQLite::SQLite3
                                         GTest::gtest_main)
gtest_discover_tests(store_test PROPERTIES LABELS store)
