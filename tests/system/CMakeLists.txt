# Process-level suites: the CLI, the service, faults, security and deployment, each against the
# built `swarmgrid` binary.
add_subdirectory(cli)
add_subdirectory(service)
add_subdirectory(method)
add_subdirectory(faults)
add_subdirectory(security)
add_subdirectory(deploy)
