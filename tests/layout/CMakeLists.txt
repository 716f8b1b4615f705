# The tree's own rules: every #include follows the dependency table of docs/design.md, no
# decision path calls libm, every C++ file is formatted, and every ctest label the docs tell a
# reader to run selects a test.
find_package(Python3 REQUIRED COMPONENTS Interpreter)

add_test(NAME layout_includes
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.py
                 ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/docs/design.md)
set_tests_properties(layout_includes PROPERTIES LABELS layout)
# The check itself: a small tree breaking each rule once must fail with the offending line.
add_test(NAME layout_includes_check_refuses
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_includes_test.py
                 ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.py)
set_tests_properties(layout_includes_check_refuses PROPERTIES LABELS layout)

# The simulator, the strategies and their arithmetic call no inexact libm function
# (docs/design.md, Determinism); the second test proves on a small tree that the check can fail.
add_test(NAME layout_portable_math
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_portable_math.py
                 ${PROJECT_SOURCE_DIR} sim strategy numeric)
set_tests_properties(layout_portable_math PROPERTIES LABELS layout)
add_test(NAME layout_portable_math_check_refuses
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_portable_math.py --self-test)
set_tests_properties(layout_portable_math_check_refuses PROPERTIES LABELS layout)

# Every C++ file formatted as .clang-format says (clang-format --dry-run -Werror).
find_program(SWARMGRID_CLANG_FORMAT NAMES clang-format clang-format-14 REQUIRED)
add_test(NAME layout_format
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_format.py
                 ${SWARMGRID_CLANG_FORMAT} ${PROJECT_SOURCE_DIR})
set_tests_properties(layout_format PROPERTIES LABELS layout)

add_test(NAME layout_labels
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_labels.py
                 ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR} ${CMAKE_CTEST_COMMAND})
set_tests_properties(layout_labels PROPERTIES LABELS layout)
