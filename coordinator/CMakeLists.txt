# The scheduler: job queue, leases, heartbeats, requeue, persistence, progress.
add_library(swarmgrid_coordinator STATIC coordinator.cpp method_search.cpp peers.cpp progress.cpp
                                         result_check.cpp scheduler.cpp writer.cpp zap.cpp)
target_include_directories(swarmgrid_coordinator PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmgrid_coordinator PUBLIC swarmgrid_proto swarmgrid_store Threads::Threads
                                            PRIVATE swarmgrid_common swarmgrid_search swarmgrid_sim
                                                    swarmgrid_strategy)
