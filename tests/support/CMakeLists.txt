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
