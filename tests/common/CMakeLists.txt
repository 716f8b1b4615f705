# The bottom layer: exact decimals.
add_executable(decimal_test decimal_test.cpp)
target_link_libraries(decimal_test PRIVATE swarmgrid_common GTest::gtest_main)
gtest_discover_tests(decimal_test PROPERTIES LABELS common)
