# The controllers (pure library, with their configuration: controller_config.h) and the controller process.
add_library(foresight_mpc STATIC controller.cpp controller_config.cpp stiffness.cpp predictor.cpp empi.cpp joint_predictor.cpp
  joint_mpc.cpp baselines.cpp nlp.cpp nlp_controller.cpp optimality.cpp shooting.cpp)
target_include_directories(foresight_mpc PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(foresight_mpc PUBLIC foresight_arm foresight_planner Eigen3::Eigen foresight_config_proto foresight_core PRIVATE foresight_warnings)
target_link_libraries(foresight_mpc PRIVATE PkgConfig::IPOPT)  # nlp.cpp: the full-horizon NLP (eq 5.34-5.36)

# The controller as a component (pure step object over topic types: no DDS).
add_library(foresight_mpc_component STATIC controller_component.cpp nlp_component.cpp)
target_link_libraries(foresight_mpc_component PUBLIC foresight_mpc foresight_component PRIVATE foresight_warnings)

add_library(foresight_mpc_node STATIC controller_node.cpp nlp_node.cpp controller_files.cpp)
target_link_libraries(foresight_mpc_node PUBLIC foresight_mpc_component foresight_dds CLI11::CLI11 PRIVATE foresight_warnings)

# Per-step compute of the controllers (Google Benchmark).
add_executable(bench_mpc bench_mpc.cpp)
target_link_libraries(bench_mpc PRIVATE foresight_mpc foresight_core benchmark::benchmark foresight_warnings)
# One full-horizon NLP solve (Ipopt) against the horizon, free motion and contact.
add_executable(bench_nlp bench_nlp.cpp)
target_link_libraries(bench_nlp PRIVATE foresight_mpc foresight_core benchmark::benchmark foresight_warnings)
