# Search strategies: `ctest -L strategy`.
foreach(name strategy_test)
  add_executable(strategy_${name} ${name}.cpp)
  target_link_libraries(strategy_${name} PRIVATE swarmgrid_strategy GTest::gtest_main)
  gtest_discover_tests(strategy_${name} PROPERTIES LABELS strategy DISCOVERY_TIMEOUT 30)
endforeach()

