# Reference trajectories (pure library) and the planner process.
add_library(foresight_planner STATIC trajectory.cpp)
target_include_directories(foresight_planner PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(foresight_planner PUBLIC Eigen3::Eigen foresight_config_proto PRIVATE foresight_warnings)
