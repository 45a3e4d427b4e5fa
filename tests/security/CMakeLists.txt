# DDS Security end to end: a probe participant (no identity, or one not permitted) against a secured run.
add_executable(security_probe security_probe.cpp)
target_link_libraries(security_probe PRIVATE foresight_dds CLI11::CLI11 foresight_warnings)

add_executable(security_tests security_test.cpp)
target_include_directories(security_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(security_tests PRIVATE FORESIGHT_BIN="$<TARGET_FILE:foresight>"
  SECURITY_PROBE_BIN="$<TARGET_FILE:security_probe>" FORESIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(security_tests foresight security_probe)
target_link_libraries(security_tests PRIVATE GTest::gtest_main foresight_warnings)
gtest_discover_tests(security_tests PROPERTIES TIMEOUT 120)
