# Tests of apps/: the configuration registry and the identification experiment (thesis §6.2.2).
add_executable(apps_tests config_kinds_test.cpp identify_test.cpp)
target_link_libraries(apps_tests PRIVATE foresight_config_kinds foresight_identify GTest::gtest_main foresight_warnings)
include(GoogleTest)
gtest_discover_tests(apps_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
