# The bottom layer: exact decimals.
add_executable(decimal_test decimal_test.cpp)
target_link_libraries(decimal_test PRIVATE swarmgrid_common GTest::gtest_main)
gtest_discover_tests(decimal_test PROPERTIES LABELS common)

# The release a binary records names the tree it was built from, dirty or not (cmake/release.cmake).
add_test(NAME release_names_the_tree
         COMMAND ${CMAKE_COMMAND} -DRELEASE=${PROJECT_SOURCE_DIR}/cmake/release.cmake
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/release-test -P ${CMAKE_CURRENT_SOURCE_DIR}/release_test.cmake)
set_tests_properties(release_names_the_tree PROPERTIES LABELS common)
