include(GoogleTest)
# Unit tests mirror the product tree (tests/<module>/); tests/system holds the suites that run
# the real `swarmgrid` binary as processes; tests/support is what they share; tests/layout
# checks the tree itself (the include arrows of docs/design.md and the formatting).
add_subdirectory(support)
add_subdirectory(common)
add_subdirectory(sim)
add_subdirectory(spec)
add_subdirectory(store)
add_subdirectory(analysis)
add_subdirectory(proto)
add_subdirectory(coordinator)
add_subdirectory(report)
add_subdirectory(system)
add_subdirectory(layout)
