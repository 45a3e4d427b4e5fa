# Makes the Debian package of an already built tree, building nothing (the `package` target builds
# all first): CPack's DEB generator, with the CPack settings of cmake/Packaging.cmake, over the
# tree's install rules (stripped, prefix /usr). The `deb` target and tests/install run it.
# Run: cmake -DCPACK=<cpack> -DBUILD_DIR=<build tree> -DOUT=<folder> -P make_deb.cmake
cmake_minimum_required(VERSION 3.25)
if(NOT CPACK OR NOT BUILD_DIR OR NOT OUT)
  message(FATAL_ERROR "usage: cmake -DCPACK=<cpack> -DBUILD_DIR=<build tree> -DOUT=<folder> -P make_deb.cmake")
endif()
if(NOT EXISTS "${BUILD_DIR}/share/foresight/configs/plant.textproto")
  message(FATAL_ERROR "${BUILD_DIR} has no default configurations: build the foresight_defaults target first")
endif()
file(MAKE_DIRECTORY "${OUT}")
# No CMake project for CPack to install (that would first build its preinstall target, all of it):
# the project's install script instead, run by CPack into its staging folder.
execute_process(COMMAND "${CPACK}" -G DEB --config "${BUILD_DIR}/CPackConfig.cmake" -B "${OUT}"
    -D CPACK_INSTALL_CMAKE_PROJECTS= -D "CPACK_INSTALL_SCRIPTS=${BUILD_DIR}/cmake_install.cmake"
    -D CPACK_INSTALL_PREFIX=/usr -D CMAKE_INSTALL_DO_STRIP=1
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cpack failed (${rc}):\n${out}${err}")
endif()
file(REMOVE_RECURSE "${OUT}/_CPack_Packages")
file(GLOB debs "${OUT}/foresight_*.deb")
message(STATUS "Debian package: ${debs}")
