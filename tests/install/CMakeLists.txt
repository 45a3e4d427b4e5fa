# The Debian package made from this build tree, extracted into a scratch root and run from there.
add_executable(package_tests package_test.cpp)
target_link_libraries(package_tests PRIVATE GTest::gtest_main foresight_warnings)
target_include_directories(package_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(package_tests PRIVATE FORESIGHT_CMAKE="${CMAKE_COMMAND}" FORESIGHT_CPACK="${CMAKE_CPACK_COMMAND}"
  FORESIGHT_BUILD_DIR="${CMAKE_BINARY_DIR}" FORESIGHT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(package_tests foresight foresight_defaults)
gtest_discover_tests(package_tests PROPERTIES TIMEOUT 90 LABELS install)

# Where the program finds its data (components/core/data_paths.h), from the build tree.
add_executable(data_paths_tests data_paths_test.cpp)
target_link_libraries(data_paths_tests PRIVATE foresight_core GTest::gtest_main foresight_warnings)
target_compile_definitions(data_paths_tests PRIVATE FORESIGHT_BUILD_DIR="${CMAKE_BINARY_DIR}"
  FORESIGHT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(data_paths_tests foresight_defaults)
gtest_discover_tests(data_paths_tests PROPERTIES TIMEOUT 30 LABELS install)
