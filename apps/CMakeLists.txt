# The `foresight` program: every subcommand and component process in one binary. apps/ is the top
# folder: it may include every library; none includes it (tests/layering).

# The one table of component kinds (entry point, configuration, Health key, real-time priority,
# ports): the subcommands, `foresight config`, run's real-time plan and the Security grants.
add_library(foresight_component_kinds STATIC component_kinds.cpp)
target_include_directories(foresight_component_kinds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(foresight_component_kinds PUBLIC foresight_arm foresight_planner foresight_estimator foresight_mpc
  foresight_launcher foresight_security foresight_recorder_config foresight_gateway_config foresight_plant_node
  foresight_gateway_node foresight_planner_node foresight_mpc_node foresight_estimator_node foresight_recorder
  PRIVATE foresight_warnings)

# The identification experiment in one process (plant + stiffness controller + excitation + RLS):
# an application composing the plant, planner, mpc and estimator libraries.
add_library(foresight_identify STATIC identify/identify.cpp)
target_link_libraries(foresight_identify PUBLIC foresight_estimator foresight_plant foresight_planner foresight_mpc
  foresight_core PRIVATE foresight_warnings)

# `foresight run`, part 1: the plan (pure: options and scenario in, every file of the run out).
add_library(foresight_run_plan STATIC run_plan.cpp)
target_include_directories(foresight_run_plan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(foresight_run_plan PUBLIC foresight_component_kinds PRIVATE foresight_warnings)

# The program; `foresight run`'s parts 2 and 3 (the launch and monitor, the report) are run_monitor.cpp
# and run_report.cpp.
add_executable(foresight main.cpp compare_cmd.cpp config_cmd.cpp run_cmd.cpp run_monitor.cpp run_report.cpp
  launch_cmd.cpp launch_results.cpp group_cmd.cpp optimality_cmd.cpp security_cmd.cpp identify/identify_cmd.cpp)
target_include_directories(foresight PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(foresight PRIVATE FORESIGHT_VERSION_STRING="${FORESIGHT_VERSION}-${FORESIGHT_GIT}")
target_link_libraries(foresight PRIVATE foresight_warnings foresight_core foresight_dds foresight_launcher CLI11::CLI11
  foresight_planner_node foresight_mpc_node foresight_plant_node foresight_sim_cli foresight_estimator_node
  foresight_component_kinds foresight_run_plan foresight_identify foresight_recorder_config foresight_recorder foresight_gateway_node
  foresight_test_fixtures)  # compare --grid runs the in-process closed loop
