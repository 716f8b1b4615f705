# Presentation: the only code that uses cairo (one canvas, colours, figures) and the text
# renderings (tables, the terminal heatmap).
add_library(swarmgrid_render STATIC
  arena.cpp
  canvas.cpp
  colour.cpp
  convergence_figure.cpp
  heatmap_figure.cpp
  heatmap_text.cpp
  table_text.cpp
  validation_figure.cpp)
target_include_directories(swarmgrid_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmgrid_render PUBLIC swarmgrid_analysis swarmgrid_sim
                                       PRIVATE swarmgrid_common PkgConfig::CAIRO)
