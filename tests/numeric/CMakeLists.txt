# The portable arithmetic: the generator, the functions against a long-double reference, the
# statistics: `ctest -L numeric`.
foreach(name rng_test portable_math_test stats_test)
  add_executable(numeric_${name} ${name}.cpp)
  target_link_libraries(numeric_${name} PRIVATE swarmgrid_numeric GTest::gtest_main)
  gtest_discover_tests(numeric_${name} PROPERTIES LABELS numeric DISCOVERY_TIMEOUT 30)
endforeach()
