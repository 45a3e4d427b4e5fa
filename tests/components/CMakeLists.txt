# Tests of the component framework (components/framework/): pure, no DDS.
add_executable(components_tests run_end_test.cpp)
target_link_libraries(components_tests PRIVATE foresight_component GTest::gtest_main foresight_warnings)
include(GoogleTest)
gtest_discover_tests(components_tests DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)
