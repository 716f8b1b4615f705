# The search model: specs, presets, job enumeration, scenario JSON, and the published results
# (jobs of the paper presets rerun bit for bit).
foreach(name spec_test method_spec_test scenario_json_test published_results_test)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE swarmgrid_search swarmgrid_sim swarmgrid_test_support
                                        GTest::gtest_main)
  gtest_discover_tests(${name} PROPERTIES LABELS search)
endforeach()
