# Search strategies and their statistics: `ctest -L strategy`.
foreach(name stats_test strategy_test)
  add_executable(strategy_${name} ${name}.cpp)
  target_link_libraries(strategy_${name} PRIVATE swarmgrid_strategy GTest::gtest_main)
  gtest_discover_tests(strategy_${name} PROPERTIES LABELS strategy DISCOVERY_TIMEOUT 30)
endforeach()

# Method searches through the real binary (`swarmgrid run`, coordinator and workers, SIGKILL).
find_package(SQLite3 REQUIRED)
add_executable(strategy_method_search_test method_search_test.cpp)
target_link_libraries(strategy_method_search_test PRIVATE swarmgrid_test_support SQLite::SQLite3
                                                          nlohmann_json::nlohmann_json GTest::gtest_main)
gtest_discover_tests(strategy_method_search_test PROPERTIES LABELS "strategy;service" TIMEOUT 300)
