# Arithmetic the modules share: the one random generator, portable exp/log/pow/lgamma/erfc, statistics.
add_library(swarmgrid_numeric STATIC elementary.cpp special.cpp stats.cpp)
target_include_directories(swarmgrid_numeric PUBLIC ${PROJECT_SOURCE_DIR})
