cmake_minimum_required(VERSION 3.25)
project(swarmgrid VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SWARMGRID_WERROR "Treat warnings as errors (CI builds)" OFF)
option(SWARMGRID_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SWARMGRID_BUILD_BENCH "Build the Google Benchmark programs" ON)

# Bit-identical trajectories on every x86-64 machine: no fused multiply-add contraction,
# no fast-math, no -march=native (DESIGN §2, Determinism). -fno-math-errno changes no value:
# it only lets sqrt skip setting errno.
add_compile_options(-ffp-contract=off -fno-fast-math -fno-math-errno -Wall -Wextra -Wpedantic -Wshadow
                    -Wconversion -Wno-sign-conversion)
if(SWARMGRID_WERROR)
  add_compile_options(-Werror)
endif()

string(TOUPPER "${CMAKE_BUILD_TYPE}" _build_type_upper)
set(SWARMGRID_CXX_FLAGS "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_build_type_upper}} -ffp-contract=off -fno-fast-math -fno-math-errno")
string(STRIP "${SWARMGRID_CXX_FLAGS}" SWARMGRID_CXX_FLAGS)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)

# Dependencies point one way: cli -> coordinator, worker -> common, proto -> sim (DESIGN §1).
foreach(dir sim proto common coordinator worker cli)
  if(EXISTS ${CMAKE_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

if(SWARMGRID_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SWARMGRID_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  if(EXISTS ${CMAKE_SOURCE_DIR}/bench/CMakeLists.txt)
    add_subdirectory(bench)
  endif()
endif()

include(cmake/packaging.cmake)
