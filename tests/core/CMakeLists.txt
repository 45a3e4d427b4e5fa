add_executable(core_tests config_test.cpp measures_test.cpp trajectory_test.cpp approach_test.cpp)
target_link_libraries(core_tests PRIVATE foresight_core foresight_component foresight_arm foresight_planner GTest::gtest_main foresight_warnings)
gtest_discover_tests(core_tests)

# The DDS layer's writer identities, the one-writer check and the per-robot reader filter (real
# participants on loopback).
add_executable(dds_tests dds_identity_test.cpp dds_robot_filter_test.cpp)
target_link_libraries(dds_tests PRIVATE foresight_dds GTest::gtest_main foresight_warnings)
gtest_discover_tests(dds_tests)
