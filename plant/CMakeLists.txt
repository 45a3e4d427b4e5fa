# Arm model, friction, contact, integrator, sensors and actuators (pure), and the sim-plant process.
# The model every consumer shares (the plant and the controllers' predictors and NLP): the arm
# (arm.h), its contact with the wall (contact.h) and joint friction (friction.h), templates over the
# scalar (dual.h), and the plant's configuration (defaults and checks of PlantConfig, its arm and
# environment): plant_config.h.
add_library(foresight_arm STATIC arm.cpp contact.cpp friction.cpp plant_config.cpp)
target_include_directories(foresight_arm PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(foresight_arm PUBLIC Eigen3::Eigen foresight_config_proto foresight_core PRIVATE foresight_warnings)

# The pure sim-plant model (no DDS, no files, no clock).
add_library(foresight_plant STATIC sensors.cpp plant.cpp)
target_include_directories(foresight_plant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(foresight_plant PUBLIC foresight_arm Eigen3::Eigen foresight_core PRIVATE foresight_warnings)

# `foresight sim`: open-loop run from a torque CSV.
find_package(CLI11 REQUIRED)
add_library(foresight_sim_cli STATIC sim_cli.cpp)
target_link_libraries(foresight_sim_cli PUBLIC foresight_plant PRIVATE CLI11::CLI11 foresight_warnings)

# Plant step cost.
add_executable(bench_plant bench_plant.cpp)
target_link_libraries(bench_plant PRIVATE foresight_plant benchmark::benchmark foresight_warnings)

# The sim plant behind the plant seam (pure: no DDS).
add_library(foresight_sim_plant STATIC sim_plant.cpp)
target_link_libraries(foresight_sim_plant PUBLIC foresight_plant foresight_component PRIVATE foresight_warnings)

# The sim-plant process: the plant driver runs the sim plant over DDS.
add_library(foresight_plant_node STATIC plant_node.cpp)
target_link_libraries(foresight_plant_node PUBLIC foresight_sim_plant foresight_dds CLI11::CLI11 PRIVATE foresight_warnings)
