# Wire messages between coordinator and worker: types, JSON codec, ZeroMQ framing, CURVE keys.
add_library(swarmgrid_proto STATIC codec.cpp curve.cpp endpoint.cpp sim_result.cpp wire.cpp)
target_include_directories(swarmgrid_proto PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmgrid_proto PUBLIC swarmgrid_sim nlohmann_json::nlohmann_json cppzmq)
