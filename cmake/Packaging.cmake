# Install rules and the Debian package (CPack, DEB generator): the `foresight` program in
# <prefix>/bin, its data in <prefix>/share/foresight (components/core/data_paths.h finds it from the
# program's own path): the default configurations, the scenarios, the example launch files and the
# IDL. `cmake --build build --target package` makes build/foresight_<version>_<arch>.deb;
# `cmake --install build --prefix DIR` installs the same tree.
include(GNUInstallDirs)

set(FORESIGHT_SHARE "${CMAKE_INSTALL_DATADIR}/foresight")
# The build tree mirrors the installed layout (build/bin, build/share/foresight): target
# foresight_defaults (part of all) writes the defaults there whenever the program changes, and the
# program of the build tree finds them.
set(FORESIGHT_BUILD_SHARE "${CMAKE_BINARY_DIR}/share/foresight")
add_custom_command(OUTPUT ${FORESIGHT_BUILD_SHARE}/configs/.stamp
  COMMAND ${CMAKE_COMMAND} -DFORESIGHT=$<TARGET_FILE:foresight> -DOUT=${FORESIGHT_BUILD_SHARE}/configs
          -P ${CMAKE_SOURCE_DIR}/cmake/default_configs.cmake
  COMMAND ${CMAKE_COMMAND} -E touch ${FORESIGHT_BUILD_SHARE}/configs/.stamp
  DEPENDS foresight ${CMAKE_SOURCE_DIR}/cmake/default_configs.cmake
  COMMENT "Writing the default configurations to ${FORESIGHT_BUILD_SHARE}/configs" VERBATIM)
add_custom_target(foresight_defaults ALL DEPENDS ${FORESIGHT_BUILD_SHARE}/configs/.stamp)

install(TARGETS foresight RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${FORESIGHT_BUILD_SHARE}/configs DESTINATION ${FORESIGHT_SHARE} FILES_MATCHING PATTERN "*.textproto")
install(DIRECTORY ${CMAKE_SOURCE_DIR}/planner/scenarios/ DESTINATION ${FORESIGHT_SHARE}/scenarios
  FILES_MATCHING PATTERN "*.textproto")
install(DIRECTORY ${CMAKE_SOURCE_DIR}/launch/ DESTINATION ${FORESIGHT_SHARE}/launch
  FILES_MATCHING PATTERN "*.textproto")
install(FILES ${CMAKE_SOURCE_DIR}/idl/foresight.idl ${CMAKE_SOURCE_DIR}/idl/config.proto
  DESTINATION ${FORESIGHT_SHARE}/idl)
install(FILES ${CMAKE_SOURCE_DIR}/README.md ${CMAKE_SOURCE_DIR}/docs/design.md
  ${CMAKE_SOURCE_DIR}/gateway/PROTOCOL.md ${CMAKE_SOURCE_DIR}/LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})
# Debian policy: the licence in the machine-readable copyright file of usr/share/doc/<package>/.
install(FILES ${CMAKE_SOURCE_DIR}/cmake/copyright.in DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/foresight RENAME copyright)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME foresight)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "Foresight")
set(CPACK_RESOURCE_FILE_LICENSE ${CMAKE_SOURCE_DIR}/LICENSE)
set(CPACK_DEBIAN_PACKAGE_LICENSE Apache-2.0)
set(CPACK_PACKAGE_CONTACT "Foresight maintainers <foresight@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
  "distributed model predictive force/motion control of a robot arm over Cyclone DDS")
set(CPACK_PACKAGE_DESCRIPTION
  "Every component (sim plant or hardware gateway, planner, estimators, controllers, recorder) is a
subcommand of one program, `foresight`, and its own process on Cyclone DDS. The package holds the
program, its default configurations, the thesis scenario, example launch files and the IDL.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)  # the build's debug information stays in the build tree
set(CPACK_INSTALL_DEFAULT_DIRECTORY_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ
  GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # foresight_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "gnuplot-nox")  # foresight plot
# The runtime libraries the program links (Cyclone DDS, Ipopt, protobuf, zstd, lz4), from the
# shlibs of the packages that hold them; without dpkg-shlibdeps, Debian 12's package names.
find_program(DPKG_SHLIBDEPS dpkg-shlibdeps)
if(DPKG_SHLIBDEPS)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
else()
  set(CPACK_DEBIAN_PACKAGE_DEPENDS "libddsc0debian, coinor-libipopt1v5, libprotobuf32, libzstd1, liblz4-1")
endif()
include(CPack)

# `cmake --build build --target deb`: the package of the program alone (builds the program and its
# defaults, not the tests), into the build folder.
add_custom_target(deb
  COMMAND ${CMAKE_COMMAND} -DCPACK=${CMAKE_CPACK_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DOUT=${CMAKE_BINARY_DIR}
          -P ${CMAKE_SOURCE_DIR}/cmake/make_deb.cmake
  DEPENDS foresight foresight_defaults COMMENT "Making the Debian package" VERBATIM)
