# The search model: specs, presets, job enumeration, scenario JSON, and the published results
# (jobs of the published databases rerun bit for bit, their method searches replayed).
foreach(name spec_test method_spec_test scenario_json_test published_results_test
             published_replay_test)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE swarmgrid_search swarmgrid_sim swarmgrid_test_support
                                        GTest::gtest_main)
  gtest_discover_tests(${name} PROPERTIES LABELS search)
endforeach()

# Every published database is pinned by SHA-256 in docs/results/SHA256SUMS (the reruns above
# take each file's spec and expected values from the file itself), and the check can fail.
add_test(NAME published_databases_pinned
         COMMAND ${CMAKE_COMMAND} -DRESULTS=${PROJECT_SOURCE_DIR}/docs/results
                 -DMANIFEST=${PROJECT_SOURCE_DIR}/docs/results/SHA256SUMS
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_manifest.cmake)
add_test(NAME published_databases_pin_check_refuses
         COMMAND ${CMAKE_COMMAND} -DCHECK=${CMAKE_CURRENT_SOURCE_DIR}/check_manifest.cmake
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/manifest-check
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_manifest_refuses.cmake)
set_tests_properties(published_databases_pinned published_databases_pin_check_refuses
                     PROPERTIES LABELS search)
