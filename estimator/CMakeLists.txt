# Estimators (pure library): force bias, filter and contact detection; RLS identification of the
# arm; the identification excitation. Processes: `foresight force`, `foresight rls`, `foresight identify`.
add_library(foresight_estimator STATIC filters.cpp force.cpp rls.cpp excitation.cpp)
target_include_directories(foresight_estimator PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(foresight_estimator PUBLIC foresight_arm Eigen3::Eigen foresight_config_proto
  PRIVATE foresight_warnings)

# The identification experiment in one process (plant + stiffness controller + excitation + RLS).
add_library(foresight_identify STATIC identify.cpp)
target_link_libraries(foresight_identify PUBLIC foresight_estimator foresight_plant foresight_mpc foresight_core
  PRIVATE foresight_warnings)

# The estimators as components (pure step objects over topic types: no DDS).
add_library(foresight_estimator_component STATIC estimator_components.cpp)
target_link_libraries(foresight_estimator_component PUBLIC foresight_estimator foresight_component
  PRIVATE foresight_warnings)

# The processes and `foresight identify` (linked into the foresight program).
add_library(foresight_estimator_node STATIC force_node.cpp rls_node.cpp identify_cmd.cpp)
target_include_directories(foresight_estimator_node PRIVATE ${CMAKE_SOURCE_DIR}/apps)
target_link_libraries(foresight_estimator_node PUBLIC foresight_identify foresight_estimator_component foresight_dds CLI11::CLI11
  PRIVATE foresight_warnings)
