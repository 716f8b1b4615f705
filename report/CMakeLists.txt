# `swarmgrid report`: opens the databases, asks analysis/ and render/, writes report.md.
add_library(swarmgrid_report STATIC comparison_section.cpp markdown.cpp method_section.cpp report.cpp)
target_include_directories(swarmgrid_report PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmgrid_report PUBLIC swarmgrid_analysis swarmgrid_store swarmgrid_sim
                                       PRIVATE swarmgrid_render swarmgrid_common)
