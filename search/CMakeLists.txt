# The search model: specs and their JSON, presets, job enumeration and identity, scenario JSON.
add_library(swarmgrid_search STATIC jobs.cpp json_input.cpp method_spec.cpp presets.cpp
                                  scenario_json.cpp spec.cpp grid_spec.cpp spec_parse.cpp spec_reader.cpp
                                  spec_writer.cpp)
target_include_directories(swarmgrid_search PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmgrid_search PUBLIC swarmgrid_common swarmgrid_sim swarmgrid_strategy
                                            nlohmann_json::nlohmann_json)
