# The stateless worker: connect, register, run sim jobs on N threads, report (DESIGN §4).
find_package(Threads REQUIRED)

add_library(swarmgrid_worker STATIC pool.cpp worker.cpp)
target_include_directories(swarmgrid_worker PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(swarmgrid_worker PUBLIC swarmgrid_proto swarmgrid_common swarmgrid_sim
                                              Threads::Threads)
