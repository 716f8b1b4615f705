# What every test folder that runs the real `swarmgrid` binary or reads its databases shares:
# processes (fork/exec, logs, signals, timeouts, resource limits), temp dirs, free ports, and
# SQL rows from a store file read independently of store/ (sql.h), and the store fixtures
# (test_util.h), and spec texts several tests share (spec_texts.h). Tests include "process.h",
# "spawn.h", "sql.h", "test_util.h" and "spec_texts.h".

add_library(swarmgrid_test_support STATIC process.cpp spawn.cpp)
target_include_directories(swarmgrid_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The source tree, for the tests of what it commits (README commands, docs/results): read, never
# written by a test.
target_compile_definitions(swarmgrid_test_support PUBLIC SWARMGRID_EXE="$<TARGET_FILE:swarmgrid>"
                           SWARMGRID_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(swarmgrid_test_support PUBLIC SQLite::SQLite3)
add_dependencies(swarmgrid_test_support swarmgrid)

# Under CI=true a skipped gtest fails: skips_fail_under_ci.cpp, compiled once and linked into
# every gtest executable by tests/CMakeLists.txt; the probe proves it both ways.
add_library(swarmgrid_skips_fail_under_ci OBJECT skips_fail_under_ci.cpp)
target_link_libraries(swarmgrid_skips_fail_under_ci PRIVATE GTest::gtest)
add_executable(skip_probe_test skip_probe_test.cpp)
target_link_libraries(skip_probe_test PRIVATE GTest::gtest_main)
add_test(NAME skip_fails_under_ci
         COMMAND ${CMAKE_COMMAND} -DPROBE=$<TARGET_FILE:skip_probe_test>
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_skip_rule.cmake)
set_tests_properties(skip_fails_under_ci PROPERTIES LABELS layout)
