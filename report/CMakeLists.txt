# `swarmgrid report`: reads the databases, calls analysis and render, writes report.md.
add_library(swarmgrid_report STATIC report.cpp)
target_include_directories(swarmgrid_report PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmgrid_report PUBLIC swarmgrid_store swarmgrid_sim
                                       PRIVATE swarmgrid_analysis swarmgrid_render swarmgrid_common
                                               SQLite::SQLite3 PkgConfig::CAIRO)
