# Dependencies point down (issue 9): no layer includes one above it in components/measures,
# components/core, components/framework, components/security, components/dds, components/launcher,
# plant, gateway, planner, estimator, mpc, recording, apps (check_includes.cmake).
add_test(NAME include_layering
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.cmake)
# The check itself: bad/ holds an upward include (plant -> mpc), an include of apps/, the framework
# including the DDS layer and a source of components/ in no layer; each must be reported.
add_test(NAME include_layering_catches_violations
  COMMAND ${CMAKE_COMMAND} -DCHECK=${CMAKE_CURRENT_SOURCE_DIR}/check_includes.cmake
  -DBAD=${CMAKE_CURRENT_SOURCE_DIR}/bad -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_violations.cmake)
