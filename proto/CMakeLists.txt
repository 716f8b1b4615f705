# Wire messages between coordinator and worker: types, JSON codec, ZeroMQ framing (DESIGN §4).
find_package(cppzmq REQUIRED)

add_library(swarmgrid_proto STATIC codec.cpp curve.cpp endpoint.cpp wire.cpp)
target_include_directories(swarmgrid_proto PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(swarmgrid_proto PUBLIC nlohmann_json::nlohmann_json cppzmq)
