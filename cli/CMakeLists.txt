# The single `swarmgrid` executable, placed at the build root (build/swarmgrid).
# Adding a command: one new <name>_command.cpp in this list (see commands.h).
add_executable(swarmgrid
  main.cpp
  simulate_command.cpp
  presets_command.cpp
  spec_command.cpp
  status_command.cpp
  query_command.cpp
  heatmap_command.cpp
  retry_command.cpp
  run_command.cpp
  coordinator_command.cpp
  worker_command.cpp
  keygen_command.cpp
  scenario_flags.cpp
  render_command.cpp
  report_command.cpp
  serve_command.cpp
)
target_link_libraries(swarmgrid PRIVATE swarmgrid_coordinator swarmgrid_worker swarmgrid_serve swarmgrid_report
                                        swarmgrid_render swarmgrid_analysis swarmgrid_store
                                        swarmgrid_search swarmgrid_proto swarmgrid_sim
                                        swarmgrid_common CLI11::CLI11 nlohmann_json::nlohmann_json)
set_target_properties(swarmgrid PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
