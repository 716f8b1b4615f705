# The live dashboard (`swarmgrid serve`): an HTTP server on cpp-httplib, a JSON API over
# read-only stores, and the page (plain JS and SVG) compiled into the binary.
set(SERVE_ASSETS index.html app.js style.css favicon.svg)
set(SERVE_ASSETS_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/serve_assets.cpp)
list(TRANSFORM SERVE_ASSETS PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/assets/ OUTPUT_VARIABLE
     SERVE_ASSET_PATHS)
add_custom_command(
  OUTPUT ${SERVE_ASSETS_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${SERVE_ASSETS_CPP} -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/assets
          "-DFILES=${SERVE_ASSETS}" -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${SERVE_ASSET_PATHS} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  COMMENT "Compiling the dashboard's page into the binary"
  VERBATIM)

add_library(swarmgrid_serve STATIC api.cpp http.cpp routes.cpp server.cpp snapshot.cpp
                                   ${SERVE_ASSETS_CPP})
target_include_directories(swarmgrid_serve PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmgrid_serve PRIVATE swarmgrid_render swarmgrid_analysis swarmgrid_store
                                              swarmgrid_search swarmgrid_strategy swarmgrid_sim
                                              swarmgrid_common
                                              PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
                                              Threads::Threads)
