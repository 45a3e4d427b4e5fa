# Sim-plant tests: each asserts a physical or numerical fact (tests/plant mirrors plant/).
add_executable(plant_tests
  contact_test.cpp
  dynamics_test.cpp
  friction_test.cpp
  model_test.cpp
  surface_test.cpp
  sensors_test.cpp
  sim_cli_test.cpp)
target_link_libraries(plant_tests PRIVATE foresight_plant foresight_sim_cli GTest::gtest_main foresight_warnings)
target_compile_definitions(plant_tests PRIVATE PLANT_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
gtest_discover_tests(plant_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
