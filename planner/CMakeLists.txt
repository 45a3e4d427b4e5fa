# Reference trajectories (pure library): scenario segments, the identification excitation, and the
# planner's configuration (planner_config.h); and the planner process.
add_library(foresight_planner STATIC trajectory.cpp approach.cpp excitation.cpp planner_config.cpp)
target_include_directories(foresight_planner PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(foresight_planner PUBLIC foresight_arm Eigen3::Eigen foresight_config_proto foresight_core
  PRIVATE foresight_warnings)

# The planner component (pure step object: no DDS) and its process.
add_library(foresight_planner_component STATIC planner_component.cpp)
target_link_libraries(foresight_planner_component PUBLIC foresight_planner foresight_component
  PRIVATE foresight_warnings)

add_library(foresight_planner_node STATIC planner_node.cpp)
target_link_libraries(foresight_planner_node PUBLIC foresight_planner_component foresight_dds CLI11::CLI11 PRIVATE foresight_warnings)
