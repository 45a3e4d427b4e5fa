# Arm model, friction, contact, integrator, sensors and actuators (pure), and the sim-plant process.
add_library(foresight_arm STATIC arm.cpp)
target_include_directories(foresight_arm PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(foresight_arm PUBLIC Eigen3::Eigen foresight_config_proto PRIVATE foresight_warnings)
