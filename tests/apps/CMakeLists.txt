# Tests of apps/: the table of component kinds, run's plan and the identification experiment (thesis §6.2.2).
add_executable(apps_tests component_kinds_test.cpp run_plan_test.cpp identify_test.cpp)
target_link_libraries(apps_tests PRIVATE foresight_component_kinds foresight_run_plan foresight_identify GTest::gtest_main foresight_warnings)
include(GoogleTest)
gtest_discover_tests(apps_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# Refusing bad files before anything starts (issue 14), and a fixed-seed sweep of mutated files.
add_executable(config_check_tests config_check_test.cpp)
target_link_libraries(config_check_tests PRIVATE foresight_component_kinds GTest::gtest_main foresight_warnings)
target_compile_definitions(config_check_tests PRIVATE FORESIGHT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(config_check_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

# `foresight optimality` on a short recorded run (made once: a single ctest entry).
add_executable(optimality_tests optimality_test.cpp)
target_link_libraries(optimality_tests PRIVATE GTest::gtest_main foresight_warnings)
target_include_directories(optimality_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(optimality_tests PRIVATE FORESIGHT_BIN="$<TARGET_FILE:foresight>")
add_dependencies(optimality_tests foresight)
add_test(NAME optimality_tests COMMAND optimality_tests)
set_tests_properties(optimality_tests PROPERTIES TIMEOUT 120)

# The randomized configuration fuzz (issue 25): every kind's default mutated, refused with its place
# or run finite in the in-process closed loop.
add_executable(config_fuzz_tests config_fuzz_test.cpp)
target_link_libraries(config_fuzz_tests PRIVATE foresight_component_kinds foresight_test_fixtures GTest::gtest_main foresight_warnings)
gtest_discover_tests(config_fuzz_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 180)
