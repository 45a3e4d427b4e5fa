cmake_minimum_required(VERSION 3.25)
project(foresight VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

find_package(CycloneDDS REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Protobuf REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)

# AddressSanitizer and UBSan over everything compiled (scripts/sanitize.sh builds in build-asan).
option(FORESIGHT_SANITIZE "Build with -fsanitize=address,undefined" OFF)
if(FORESIGHT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings for the project's own code only (generated code gets none of these).
add_library(foresight_warnings INTERFACE)
target_compile_options(foresight_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion -Werror=return-type)

set(FORESIGHT_VERSION "${PROJECT_VERSION}")
execute_process(COMMAND git describe --always --dirty WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
  OUTPUT_VARIABLE FORESIGHT_GIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)

enable_testing()

add_subdirectory(idl)
add_subdirectory(components)
add_subdirectory(recording)
add_subdirectory(plant)
add_subdirectory(estimator)
add_subdirectory(planner)
add_subdirectory(mpc)
add_subdirectory(gateway)
add_subdirectory(apps)
add_subdirectory(tests)

include(cmake/Packaging.cmake)
