# Presentation: the only code that uses cairo (figures, colours) and the text renderings.
add_library(swarmgrid_render STATIC heatmap_text.cpp render.cpp)
target_include_directories(swarmgrid_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmgrid_render PUBLIC swarmgrid_analysis swarmgrid_sim
                                       PRIVATE swarmgrid_common PkgConfig::CAIRO)
