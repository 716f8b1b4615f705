# Search strategies (random, CMA-ES, iterated racing) and their statistics: depends only on
# Eigen, nlohmann-json and the standard library, so any part of the service can drive it.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_library(swarmgrid_strategy STATIC cmaes.cpp factory.cpp internal.cpp race.cpp random_search.cpp stats.cpp
            strategy.cpp)
target_include_directories(swarmgrid_strategy PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(swarmgrid_strategy PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
