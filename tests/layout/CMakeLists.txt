# The tree's own rules: every #include follows the dependency table of docs/design.md, and every
# ctest label the docs tell a reader to run selects a test.
find_package(Python3 REQUIRED COMPONENTS Interpreter)

add_test(NAME layout_includes
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.py
                 ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/docs/design.md)
set_tests_properties(layout_includes PROPERTIES LABELS layout)

add_test(NAME layout_labels
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_labels.py
                 ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR} ${CMAKE_CTEST_COMMAND})
set_tests_properties(layout_labels PROPERTIES LABELS layout)
