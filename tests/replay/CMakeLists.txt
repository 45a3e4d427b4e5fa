# Replay tests (issue 5): a golden recording's inputs fed to its controller as a library must give
# commands bit-identical to the recorded ones. Goldens: tests/golden/*.mcap (tests/golden/README.md).
add_executable(replay_tests replay_test.cpp)
target_link_libraries(replay_tests PRIVATE foresight_recorder foresight_mpc GTest::gtest_main foresight_warnings)
target_compile_definitions(replay_tests PRIVATE FORESIGHT_GOLDEN_DIR="${CMAKE_SOURCE_DIR}/tests/golden")
include(GoogleTest)
gtest_discover_tests(replay_tests DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300)
