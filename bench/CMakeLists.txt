# Speed is measured here, never asserted in tests.
add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE swarmgrid_sim benchmark::benchmark)

# Coordinator dispatch cost: a no-op job runner over loopback TCP with the store enabled.
add_executable(dispatch_bench dispatch_bench.cpp)
target_link_libraries(dispatch_bench PRIVATE swarmgrid_coordinator swarmgrid_worker
                                             benchmark::benchmark)
set_target_properties(dispatch_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# 200 concurrent worker connections on one coordinator: jobs/s, p99, RSS.
add_executable(load_bench load_bench.cpp)
target_link_libraries(load_bench PRIVATE swarmgrid_coordinator)
# A 10^6-job store for measuring `swarmgrid serve` (docs/dashboard.md, "Measured").
add_executable(big_store big_store.cpp)
target_link_libraries(big_store PRIVATE swarmgrid_store swarmgrid_search swarmgrid_proto
                                        swarmgrid_sim nlohmann_json::nlohmann_json)
# The coordinator's dispatch rate with and without N clients polling a `swarmgrid serve` on the
# same store (docs/dashboard.md, "Measured").
add_executable(serve_load_bench serve_load_bench.cpp)
target_link_libraries(serve_load_bench PRIVATE swarmgrid_coordinator swarmgrid_worker
                                               PkgConfig::HTTPLIB)
target_compile_definitions(serve_load_bench PRIVATE SWARMGRID_EXE="$<TARGET_FILE:swarmgrid>")
add_dependencies(serve_load_bench swarmgrid)
