# Simulator tests. Every test carries the ctest label `sim`: `ctest -L sim`.
find_package(Threads REQUIRED)

set(SWARMGRID_SIM_TESTS
  trig_test
  rng_test
  kinematics_test
  noise_test
  contacts_test
  sensor_test
  metrics_test
  determinism_test
  oracle_test
  behaviour_test)

foreach(name ${SWARMGRID_SIM_TESTS})
  add_executable(sim_${name} ${name}.cpp)
  target_link_libraries(sim_${name} PRIVATE swarmgrid_sim GTest::gtest_main Threads::Threads)
  gtest_discover_tests(sim_${name} PROPERTIES LABELS sim DISCOVERY_TIMEOUT 30)
endforeach()

# Replaces the global operator new/delete, so it is its own executable.
add_executable(sim_allocation_test allocation_test.cpp)
target_link_libraries(sim_allocation_test PRIVATE swarmgrid_sim GTest::gtest_main)
gtest_discover_tests(sim_allocation_test PROPERTIES LABELS sim DISCOVERY_TIMEOUT 30)
