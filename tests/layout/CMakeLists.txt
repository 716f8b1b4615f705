# The tree's own rules: every #include follows the dependency table of docs/design.md.
find_package(Python3 REQUIRED COMPONENTS Interpreter)

add_test(NAME layout_includes
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.py
                 ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/docs/design.md)
set_tests_properties(layout_includes PROPERTIES LABELS layout)
