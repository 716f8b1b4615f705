# What coordinator, worker and CLI share (DESIGN §1). Add new sources to this list.
set(SWARMGRID_COMMON_SOURCES
  decimal.cpp
  presets.cpp
  query.cpp
  render.cpp
  report.cpp
  scenario_json.cpp
  spec.cpp
  store.cpp
  version.cpp
)

# Build provenance: compiler and flags at configure time, the release (git describe) at every
# build, since commits happen between builds of one tree.
configure_file(version_build.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/common/version_build.h
               @ONLY)
set(SWARMGRID_RELEASE_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/common/release.h)
add_custom_target(swarmgrid_release
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUT=${SWARMGRID_RELEASE_HEADER}
          -DFALLBACK=${PROJECT_VERSION} -P ${CMAKE_SOURCE_DIR}/cmake/release.cmake
  BYPRODUCTS ${SWARMGRID_RELEASE_HEADER}
  COMMENT "Reading the release string (git describe)"
  VERBATIM)

add_library(swarmgrid_common STATIC ${SWARMGRID_COMMON_SOURCES})
target_include_directories(swarmgrid_common
  PUBLIC ${CMAKE_SOURCE_DIR}
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(swarmgrid_common PUBLIC swarmgrid_sim nlohmann_json::nlohmann_json)
add_dependencies(swarmgrid_common swarmgrid_release)

# The results store and the heatmap (issue 3): SQLite and cairo.
find_package(SQLite3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
target_link_libraries(swarmgrid_common PUBLIC SQLite::SQLite3 PRIVATE PkgConfig::CAIRO)
