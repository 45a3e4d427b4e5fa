# Tests of recording/: the MCAP library, the recorder and the recording tools (issue 5).
add_executable(recording_tests mcap_test.cpp recording_test.cpp)
target_link_libraries(recording_tests PRIVATE foresight_mcap foresight_recorder GTest::gtest_main foresight_warnings)
gtest_discover_tests(recording_tests DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300)

# The recorder and the tools on one real recorded run (made once: a single ctest entry).
find_package(ZLIB REQUIRED)
add_executable(recorded_run_tests recorded_run_test.cpp)
target_link_libraries(recorded_run_tests PRIVATE foresight_recorder ZLIB::ZLIB GTest::gtest_main foresight_warnings)
target_include_directories(recorded_run_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(recorded_run_tests PRIVATE
  FORESIGHT_BIN="$<TARGET_FILE:foresight>"
  FORESIGHT_MCAP_JS_DIR="${CMAKE_SOURCE_DIR}/tests/mcap_js")
add_dependencies(recorded_run_tests foresight)
add_test(NAME recorded_run_tests COMMAND recorded_run_tests)
set_tests_properties(recorded_run_tests PROPERTIES TIMEOUT 400)

# Replay tests: a golden recording's inputs fed to its controller as a library must give commands
# bit-identical to the recorded ones. Goldens: tests/golden/*.mcap (tests/golden/README.md).
add_executable(replay_tests replay_test.cpp)
target_link_libraries(replay_tests PRIVATE foresight_recorder foresight_mpc GTest::gtest_main foresight_warnings)
target_compile_definitions(replay_tests PRIVATE FORESIGHT_GOLDEN_DIR="${CMAKE_SOURCE_DIR}/tests/golden")
gtest_discover_tests(replay_tests DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300)

if(TARGET benchmark::benchmark)
  add_executable(bench_recorder bench_recorder.cpp)
  target_link_libraries(bench_recorder PRIVATE foresight_mcap benchmark::benchmark foresight_warnings)
endif()

# Damage (issue 14): the tools on a golden recording with a flipped byte, and the recorder on a
# closed log pipe; runs the real `foresight` program.
add_executable(recording_damage_tests damage_test.cpp)
target_link_libraries(recording_damage_tests PRIVATE foresight_recorder GTest::gtest_main foresight_warnings)
target_include_directories(recording_damage_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(recording_damage_tests PRIVATE FORESIGHT_BIN="$<TARGET_FILE:foresight>"
  FORESIGHT_GOLDEN_DIR="${CMAKE_SOURCE_DIR}/tests/golden")
add_dependencies(recording_damage_tests foresight)
gtest_discover_tests(recording_damage_tests DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300)

# The recording tools on a recording of two arms (issue 26): --robot, and every arm apart without it.
# Runs the real `foresight` program; the recording is made once (a single ctest entry).
add_executable(arms_tools_tests arms_tools_test.cpp)
target_link_libraries(arms_tools_tests PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main foresight_warnings)
target_include_directories(arms_tools_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(arms_tools_tests PRIVATE FORESIGHT_BIN="$<TARGET_FILE:foresight>")
add_dependencies(arms_tools_tests foresight)
add_test(NAME arms_tools_tests COMMAND arms_tools_tests)
set_tests_properties(arms_tools_tests PROPERTIES TIMEOUT 300)
