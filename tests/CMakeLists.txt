include(GoogleTest)
# Unit tests mirror the product tree (tests/<module>/); tests/system holds the suites that run
# the real `swarmgrid` binary as processes; tests/support is what they share; tests/layout
# checks the tree itself (the include arrows of docs/design.md and the formatting).
#
# Every test carries the label of its suite, so that one suite runs alone (layout_labels fails
# when a label named here or in the docs selects no test):
#   ctest -L common     ctest -L numeric    ctest -L sim        ctest -L search
#   ctest -L store      ctest -L analysis   ctest -L proto      ctest -L report     ctest -L cli
#   ctest -L service    ctest -L faults     ctest -L security   ctest -L fuzz
#   ctest -L deploy     ctest -L layout
add_subdirectory(support)
add_subdirectory(common)
add_subdirectory(numeric)
add_subdirectory(sim)
add_subdirectory(search)
add_subdirectory(store)
add_subdirectory(analysis)
add_subdirectory(proto)
add_subdirectory(coordinator)
add_subdirectory(report)
add_subdirectory(strategy)
add_subdirectory(serve)
add_subdirectory(system)
add_subdirectory(layout)
