# Search specs, presets, exact decimals, the SQLite store, queries and the heatmap (issue 3).
find_package(SQLite3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)

foreach(name decimal_test spec_test store_test query_test published_results_test)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE swarmgrid_common swarmgrid_test_support GTest::gtest_main)
  gtest_discover_tests(${name} PROPERTIES LABELS common)
endforeach()
target_link_libraries(store_test PRIVATE SQLite::SQLite3)
target_link_libraries(query_test PRIVATE SQLite::SQLite3 PkgConfig::CAIRO)

# The commands of this part as real processes.
add_executable(commands_test commands_test.cpp)
target_link_libraries(commands_test PRIVATE swarmgrid_common swarmgrid_test_support PkgConfig::CAIRO
                                            GTest::gtest_main)
gtest_discover_tests(commands_test PROPERTIES LABELS common)
