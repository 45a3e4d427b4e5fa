# Tests of apps/: the configuration registry and the identification experiment (thesis §6.2.2).
add_executable(apps_tests config_kinds_test.cpp identify_test.cpp)
target_link_libraries(apps_tests PRIVATE foresight_config_kinds foresight_identify GTest::gtest_main foresight_warnings)
include(GoogleTest)
gtest_discover_tests(apps_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# Refusing bad files before anything starts (issue 14), and a fixed-seed sweep of mutated files.
add_executable(config_check_tests config_check_test.cpp)
target_link_libraries(config_check_tests PRIVATE foresight_config_kinds GTest::gtest_main foresight_warnings)
target_compile_definitions(config_check_tests PRIVATE FORESIGHT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(config_check_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
