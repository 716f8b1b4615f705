# Arithmetic the modules share: the one random generator, portable exp/log/pow/lgamma/erfc.
add_library(swarmgrid_numeric STATIC elementary.cpp special.cpp)
target_include_directories(swarmgrid_numeric PUBLIC ${PROJECT_SOURCE_DIR})
