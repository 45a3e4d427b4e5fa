# The `foresight` program: every subcommand and component process in one binary.
add_executable(foresight main.cpp compare_cmd.cpp config_cmd.cpp run_cmd.cpp launch_cmd.cpp)
target_include_directories(foresight PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(foresight PRIVATE FORESIGHT_VERSION_STRING="${FORESIGHT_VERSION}-${FORESIGHT_GIT}")
target_link_libraries(foresight PRIVATE foresight_warnings foresight_core foresight_dds foresight_launcher CLI11::CLI11
  foresight_planner_node foresight_mpc_node
  foresight_test_fixtures)  # compare --grid runs the in-process closed loop
# Component libraries that exist (helpers add theirs here).
if(TARGET foresight_plant_node)
  target_link_libraries(foresight PRIVATE foresight_plant_node)
  target_compile_definitions(foresight PRIVATE FORESIGHT_HAVE_PLANT)
endif()
if(TARGET foresight_sim_cli)
  target_link_libraries(foresight PRIVATE foresight_sim_cli)
  target_compile_definitions(foresight PRIVATE FORESIGHT_HAVE_SIM)
endif()
if(TARGET foresight_recorder)
  target_link_libraries(foresight PRIVATE foresight_recorder)
  target_compile_definitions(foresight PRIVATE FORESIGHT_HAVE_RECORDER)
endif()
if(TARGET foresight_estimator_node)
  target_link_libraries(foresight PRIVATE foresight_estimator_node)
  target_compile_definitions(foresight PRIVATE FORESIGHT_HAVE_ESTIMATOR)
endif()
