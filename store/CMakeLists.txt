# The results store: the only code that uses SQLite (schema, statements, typed reads and writes).
add_library(swarmgrid_store STATIC convergence.cpp reads.cpp schema.cpp search_kinds.cpp serve_reads.cpp statement.cpp
                                   store.cpp store_file.cpp writes.cpp)
target_include_directories(swarmgrid_store PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmgrid_store PUBLIC swarmgrid_search swarmgrid_sim
                                      PRIVATE swarmgrid_common SQLite::SQLite3)
