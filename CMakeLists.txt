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
# no fast-math, no -march=native (docs/design.md, "Determinism"). -fno-math-errno changes no value:
# it only lets sqrt skip setting errno.
add_compile_options(-ffp-contract=off -fno-fast-math -fno-math-errno -Wall -Wextra -Wpedantic -Wshadow
                    -Wconversion -Wno-sign-conversion)
if(SWARMGRID_WERROR)
  add_compile_options(-Werror)
endif()

string(TOUPPER "${CMAKE_BUILD_TYPE}" _build_type_upper)
set(SWARMGRID_CXX_FLAGS "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_build_type_upper}} -ffp-contract=off -fno-fast-math -fno-math-errno")
string(STRIP "${SWARMGRID_CXX_FLAGS}" SWARMGRID_CXX_FLAGS)

# Every third-party package is found here, once; each module links the targets it uses
# (docs/design.md lists which module may use which). Eigen is found by strategy/, its only user.
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(cppzmq REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(Threads REQUIRED)

# Bottom layer first; each module only links modules added before it (docs/design.md).
add_subdirectory(common)
add_subdirectory(numeric)
add_subdirectory(strategy)
add_subdirectory(sim)
add_subdirectory(search)
add_subdirectory(proto)
add_subdirectory(store)
add_subdirectory(analysis)
add_subdirectory(render)
add_subdirectory(report)
add_subdirectory(coordinator)
add_subdirectory(worker)
add_subdirectory(serve)
add_subdirectory(cli)

if(SWARMGRID_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SWARMGRID_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

include(cmake/packaging.cmake)
