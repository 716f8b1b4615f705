# Install rules and the CPack .deb (docs/operations.md). Included last from the top CMakeLists.txt so
# every target exists. `cmake --install build --prefix P` puts the executable in P/bin and the
# documentation and deployment files in P/share/doc/swarmgrid; `cpack -G DEB` (run in the build
# tree) builds the Debian package.
include(GNUInstallDirs)
# `cpack` and the `install` target would otherwise build every test and benchmark first;
# packaging needs only the installed targets (build them before running cpack).
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY ON)

if(TARGET swarmgrid)
  install(TARGETS swarmgrid RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
endif()

set(_swarmgrid_docdir ${CMAKE_INSTALL_DATAROOTDIR}/doc/swarmgrid)
install(FILES ${CMAKE_SOURCE_DIR}/README.md DESTINATION ${_swarmgrid_docdir} COMPONENT runtime)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/docs/ DESTINATION ${_swarmgrid_docdir}
        COMPONENT runtime FILES_MATCHING PATTERN "*.md")
# Deployment files travel with the package, ready to copy: the units go to the doc dir (not
# /lib/systemd) so that installing the .deb never starts or enables a service by itself.
foreach(_d systemd slurm kubernetes)
  if(EXISTS ${CMAKE_SOURCE_DIR}/deploy/${_d})
    install(DIRECTORY ${CMAKE_SOURCE_DIR}/deploy/${_d} DESTINATION ${_swarmgrid_docdir}/deploy
            COMPONENT runtime)
  endif()
endforeach()

set(CPACK_PACKAGE_NAME swarmgrid)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "swarmgrid")
set(CPACK_PACKAGE_CONTACT "swarmgrid maintainers <swarmgrid@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Distributed grid search over an e-puck swarm simulator (ZeroMQ workers, SQLite results)")
set(CPACK_PACKAGE_FILE_NAME "swarmgrid_${PROJECT_VERSION}_amd64")
set(CPACK_GENERATOR DEB)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE amd64)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
# Depends: computed from the executable's shared libraries (libzmq5, libsqlite3-0, libcairo2,
# libstdc++6, ...) when dpkg-shlibdeps exists; otherwise the known runtime list.
find_program(SWARMGRID_DPKG_SHLIBDEPS dpkg-shlibdeps)
if(SWARMGRID_DPKG_SHLIBDEPS)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
else()
  set(CPACK_DEBIAN_PACKAGE_DEPENDS
      "libzmq5, libsqlite3-0, libcairo2, libcpp-httplib0.11, libstdc++6, libgcc-s1, libc6")
endif()
include(CPack)
