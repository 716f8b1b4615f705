# The coordinator's pieces as functions (the live coordinator is tested in tests/system).
add_executable(result_check_test result_check_test.cpp)
target_link_libraries(result_check_test PRIVATE swarmgrid_coordinator swarmgrid_worker
                                                swarmgrid_search GTest::gtest_main)
gtest_discover_tests(result_check_test PROPERTIES LABELS coordinator)

add_executable(progress_test progress_test.cpp)
target_link_libraries(progress_test PRIVATE swarmgrid_coordinator GTest::gtest_main)
gtest_discover_tests(progress_test PROPERTIES LABELS coordinator)
