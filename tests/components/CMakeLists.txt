# Tests of the component framework (components/framework/, components/dds/): the step engine with
# fake inputs, the end-of-run rule, the in-memory loop and the plant driver with a fake plant.
include(GoogleTest)

# Pure: no DDS.
add_executable(components_tests step_engine_test.cpp run_end_test.cpp memory_test.cpp)
target_link_libraries(components_tests PRIVATE foresight_component GTest::gtest_main foresight_warnings)
gtest_discover_tests(components_tests DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)

# The plant driver over a loopback DDS domain of its own (97), one test at a time on it; the echo
# component and the observer run as processes of plant_driver_peer (a process holds one domain).
add_executable(plant_driver_peer plant_driver_peer.cpp)
target_link_libraries(plant_driver_peer PRIVATE foresight_dds foresight_warnings)
add_executable(plant_driver_tests plant_driver_test.cpp)
target_link_libraries(plant_driver_tests PRIVATE foresight_dds GTest::gtest_main foresight_warnings)
target_include_directories(plant_driver_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(plant_driver_tests PRIVATE PLANT_DRIVER_PEER="$<TARGET_FILE:plant_driver_peer>")
add_dependencies(plant_driver_tests plant_driver_peer)
gtest_discover_tests(plant_driver_tests DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)
