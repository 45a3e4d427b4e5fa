# Gateway tests (tests/gateway mirrors gateway/): the protocol, the emulator and the gateway's safety.
add_executable(gateway_tests protocol_test.cpp gateway_test.cpp)
target_link_libraries(gateway_tests PRIVATE foresight_gateway foresight_sim_plant GTest::gtest_main foresight_warnings)
target_compile_definitions(gateway_tests PRIVATE GATEWAY_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}"
  FORESIGHT_EXE="$<TARGET_FILE:foresight>")
gtest_discover_tests(gateway_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
