include(GoogleTest)
# Unit tests mirror the product tree (tests/<module>/); tests/system holds the suites that run
# the real `swarmgrid` binary as processes; tests/support is what they share; tests/layout
# checks the tree itself (the include arrows of docs/design.md and the formatting).
#
# Every test carries the label of its suite, so that one suite runs alone (layout_labels fails
# when a label named here or in the docs selects no test):
#   ctest -L common     ctest -L numeric    ctest -L sim        ctest -L search
#   ctest -L store      ctest -L analysis   ctest -L proto      ctest -L report     ctest -L cli
#   ctest -L service    ctest -L faults     ctest -L security   ctest -L fuzz
#   ctest -L deploy     ctest -L layout
add_subdirectory(support)
add_subdirectory(common)
add_subdirectory(numeric)
add_subdirectory(sim)
add_subdirectory(search)
add_subdirectory(store)
add_subdirectory(analysis)
add_subdirectory(proto)
add_subdirectory(coordinator)
add_subdirectory(report)
add_subdirectory(strategy)
add_subdirectory(serve)
add_subdirectory(system)
add_subdirectory(layout)

# Every gtest executable, whatever folder defines it, links tests/support/skips_fail_under_ci.cpp
# (the object library swarmgrid_skips_fail_under_ci): under CI=true (as .ci/run is run) a
# GTEST_SKIP fails instead of passing.
function(swarmgrid_gtest_executables dir out)
  set(found "")
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(t IN LISTS targets)
    get_target_property(type ${t} TYPE)
    get_target_property(links ${t} LINK_LIBRARIES)
    if(type STREQUAL "EXECUTABLE" AND links MATCHES "GTest::gtest_main")
      list(APPEND found ${t})
    endif()
  endforeach()
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub IN LISTS subdirs)
    swarmgrid_gtest_executables(${sub} more)
    list(APPEND found ${more})
  endforeach()
  set(${out} ${found} PARENT_SCOPE)
endfunction()
swarmgrid_gtest_executables(${CMAKE_CURRENT_SOURCE_DIR} gtest_executables)
foreach(t IN LISTS gtest_executables)
  target_sources(${t} PRIVATE $<TARGET_OBJECTS:swarmgrid_skips_fail_under_ci>)
endforeach()
if(NOT gtest_executables)
  message(FATAL_ERROR "no gtest executable found under tests/: the skip rule applies to none")
endif()
