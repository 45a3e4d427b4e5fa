# The `foresight` program: every subcommand and component process in one binary.
add_executable(foresight main.cpp config_cmd.cpp run_cmd.cpp)
target_compile_definitions(foresight PRIVATE FORESIGHT_VERSION_STRING="${FORESIGHT_VERSION}-${FORESIGHT_GIT}")
target_link_libraries(foresight PRIVATE foresight_warnings foresight_core foresight_dds CLI11::CLI11
  foresight_plant_node foresight_planner_node foresight_mpc_node foresight_launcher)
