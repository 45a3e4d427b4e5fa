# Dependencies point down (issue 9): no folder includes one above it in
# components, plant, gateway, planner, estimator, mpc, recording, apps (check_includes.cmake).
add_test(NAME include_layering
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.cmake)
# The check itself: a tree with an upward include (plant -> mpc) and an include of apps/ must fail.
add_test(NAME include_layering_catches_violations
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/bad -DNO_EXCEPTIONS=1
  -P ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.cmake)
set_tests_properties(include_layering_catches_violations PROPERTIES
  PASS_REGULAR_EXPRESSION "2 include\\(s\\) against the folder order")
