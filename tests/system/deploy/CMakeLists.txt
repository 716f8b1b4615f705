# Deployment: the .deb, the systemd units, the Slurm scripts and the Kubernetes
# manifests. All labelled `deploy`:  ctest --test-dir BUILD -L deploy
find_program(SWARMGRID_BASH bash REQUIRED)
find_program(SWARMGRID_PYTHON3 python3)

# cmake --install into a prefix, cpack -G DEB, dpkg -x into a scratch root, --version from it.
add_test(NAME deploy_package
         COMMAND ${SWARMGRID_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh ${CMAKE_BINARY_DIR})
set_tests_properties(deploy_package PROPERTIES LABELS deploy TIMEOUT 180 RUN_SERIAL ON)

# systemd-analyze verify + security --offline on both units.
add_test(NAME deploy_systemd
         COMMAND ${SWARMGRID_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/systemd_test.sh ${CMAKE_SOURCE_DIR}
                 $<TARGET_FILE:swarmgrid>)
set_tests_properties(deploy_systemd PROPERTIES LABELS deploy TIMEOUT 60)

# The Slurm scripts without Slurm: bash -n, their #SBATCH resume options, and every swarmgrid
# flag they pass against the CLI's --help.
add_test(NAME deploy_slurm
         COMMAND ${SWARMGRID_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh ${CMAKE_SOURCE_DIR}
                 $<TARGET_FILE:swarmgrid>)
set_tests_properties(deploy_slurm PROPERTIES LABELS deploy TIMEOUT 60)
# The Slurm scripts on a real single-node Slurm cluster the test starts (munged, slurmctld,
# slurmd; slurm_cluster.sh): batch = both scripts undisturbed, faults = scancel of the worker
# step and of the job then resubmission, timelimit = the USR1 warning, requeue and resume.
# Needs root and Debian's slurm-wlm (deploy/setup.sh); skips without them, fails under CI=true.
foreach(part batch faults timelimit)
  add_test(NAME deploy_slurm_${part}
           COMMAND ${SWARMGRID_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/slurm_cluster_test.sh
                   ${CMAKE_SOURCE_DIR} $<TARGET_FILE:swarmgrid> ${part})
  set_tests_properties(deploy_slurm_${part} PROPERTIES LABELS deploy TIMEOUT 1200
                       SKIP_RETURN_CODE 77)
endforeach()

# Kubernetes manifests: names, labels, selectors, ports, mounts, secrets and CLI flags agree.
if(SWARMGRID_PYTHON3)
  add_test(NAME deploy_kubernetes
           COMMAND ${SWARMGRID_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/kubernetes_test.py
                   ${CMAKE_SOURCE_DIR}/deploy/kubernetes $<TARGET_FILE:swarmgrid>)
  set_tests_properties(deploy_kubernetes PROPERTIES LABELS deploy TIMEOUT 60)
else()
  message(WARNING "python3 not found: the Kubernetes manifest test (deploy_kubernetes) is not registered")
endif()

# Multi-host: coordinator and two workers in three network namespaces (veth pairs), one
# worker's link cut mid-search and restored; exactly one result per job, the cut worker's leases
# lost and the worker back. Needs root, `ip netns` and `swarmgrid keygen`; fails loudly (never
# passes) without them.
add_test(NAME netns_multihost
         COMMAND ${SWARMGRID_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/netns_test.sh $<TARGET_FILE:swarmgrid>)
set_tests_properties(netns_multihost PROPERTIES LABELS deploy TIMEOUT 240 RUN_SERIAL ON)
