# The simulator: the standard library and numeric/ only; no I/O, no JSON, no threads.
add_library(swarmgrid_sim
  contacts.cpp
  metrics.cpp
  run.cpp
  scenario.cpp
  sensor.cpp
  trig.cpp
  world.cpp)
target_include_directories(swarmgrid_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(swarmgrid_sim PUBLIC swarmgrid_numeric)
