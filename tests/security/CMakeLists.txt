# Authentication (CURVE) and hostile peers against a live coordinator (issue 5), label faults.
find_package(SQLite3 REQUIRED)
find_package(cppzmq REQUIRED)

add_executable(security_test security_test.cpp hostile_test.cpp ../service/process.cpp)
target_include_directories(security_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/service)
target_link_libraries(security_test PRIVATE swarmgrid_common swarmgrid_proto SQLite::SQLite3
                                            cppzmq GTest::gtest_main)
target_compile_definitions(security_test PRIVATE SWARMGRID_EXE="$<TARGET_FILE:swarmgrid>")
add_dependencies(security_test swarmgrid)
gtest_discover_tests(security_test PROPERTIES LABELS faults TIMEOUT 300)
