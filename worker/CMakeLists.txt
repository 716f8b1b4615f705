# The stateless worker: connect, register, run sim jobs on N threads, report. It links the
# simulator, the wire protocol and the search model only: no SQLite, no cairo.
add_library(swarmgrid_worker STATIC pool.cpp worker.cpp)
target_include_directories(swarmgrid_worker PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmgrid_worker PUBLIC swarmgrid_proto Threads::Threads
                                       PRIVATE swarmgrid_search swarmgrid_sim)
