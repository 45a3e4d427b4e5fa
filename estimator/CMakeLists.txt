# Estimators (pure library): force bias, filter and contact detection; RLS identification of the
# arm; the identification excitation. Processes: `foresight force`, `foresight rls`, `foresight identify`.
add_library(foresight_estimator STATIC filters.cpp force.cpp rls.cpp excitation.cpp)
target_include_directories(foresight_estimator PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(foresight_estimator PUBLIC foresight_arm Eigen3::Eigen foresight_config_proto
  PRIVATE foresight_warnings)
