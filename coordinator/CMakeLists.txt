# The scheduler: job queue, leases, heartbeats, requeue, persistence, progress (DESIGN §4).
find_package(Threads REQUIRED)

add_library(swarmgrid_coordinator STATIC coordinator.cpp progress.cpp writer.cpp zap.cpp)
target_include_directories(swarmgrid_coordinator PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(swarmgrid_coordinator PUBLIC swarmgrid_proto swarmgrid_common
                                                   Threads::Threads)
