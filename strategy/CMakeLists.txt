# Search strategies (random, CMA-ES, iterated racing), batch by batch: Eigen stays inside (no
# public header includes it), so any part of the service can drive a strategy.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_library(swarmgrid_strategy STATIC cmaes.cpp factory.cpp method_params.cpp race.cpp
                                      race_engine.cpp random_search.cpp shared_state.cpp space.cpp
                                      state_json.cpp strategy.cpp)
target_include_directories(swarmgrid_strategy PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmgrid_strategy PUBLIC swarmgrid_numeric nlohmann_json::nlohmann_json
                                         PRIVATE Eigen3::Eigen)
