# Estimators (pure library): force bias, filter and contact detection; RLS identification of the
# arm; their configuration (estimator_config.h). Processes: `foresight force`, `foresight rls`.
add_library(foresight_estimator STATIC filters.cpp force.cpp rls.cpp estimator_config.cpp)
target_include_directories(foresight_estimator PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(foresight_estimator PUBLIC foresight_arm Eigen3::Eigen foresight_config_proto foresight_core
  PRIVATE foresight_warnings)

# The estimators as components (pure step objects over topic types: no DDS).
add_library(foresight_estimator_component STATIC estimator_components.cpp)
target_link_libraries(foresight_estimator_component PUBLIC foresight_estimator foresight_component
  PRIVATE foresight_warnings)

# The processes (linked into the foresight program).
add_library(foresight_estimator_node STATIC force_node.cpp rls_node.cpp)
target_link_libraries(foresight_estimator_node PUBLIC foresight_estimator_component foresight_dds CLI11::CLI11
  PRIVATE foresight_warnings)
