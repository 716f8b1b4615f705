# Pure functions over stored rows: cell statistics, the heatmap grid, validation statistics,
# controllers compared on the same seeds, and the paper's numbers with the rules that compare them.
add_library(swarmgrid_analysis STATIC best.cpp cells.cpp controllers.cpp convergence.cpp heatmap.cpp
                                      paper.cpp validation.cpp)
target_include_directories(swarmgrid_analysis PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmgrid_analysis PUBLIC swarmgrid_store swarmgrid_search swarmgrid_numeric
                                         PRIVATE swarmgrid_common)
