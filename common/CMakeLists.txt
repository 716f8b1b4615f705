# The bottom layer, depending on nothing: exact decimals, text and time formatting, build info.
set(SWARMGRID_COMMON_SOURCES
  decimal.cpp
  text.cpp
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
  PUBLIC ${PROJECT_SOURCE_DIR}
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_dependencies(swarmgrid_common swarmgrid_release)
