# Gateway tests (tests/gateway mirrors gateway/): the protocol, the emulator and the gateway's safety,
# and the real-time settings and step discipline of the processes around it.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
add_executable(gateway_tests protocol_test.cpp gateway_test.cpp realtime_test.cpp watchdog_reset_test.cpp
  watchdog_test.cpp trust_test.cpp emulator_test.cpp)
target_link_libraries(gateway_tests PRIVATE foresight_gateway foresight_sim_plant foresight_launcher GTest::gtest_main
  OpenSSL::Crypto foresight_warnings)
target_compile_definitions(gateway_tests PRIVATE GATEWAY_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}"
  FORESIGHT_EXE="$<TARGET_FILE:foresight>")
gtest_discover_tests(gateway_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)

# Allocation counting replaces the global operator new: its own executable.
add_executable(gateway_no_alloc_tests no_alloc_test.cpp)
target_link_libraries(gateway_no_alloc_tests PRIVATE foresight_gateway GTest::gtest_main OpenSSL::Crypto foresight_warnings)
target_compile_definitions(gateway_no_alloc_tests PRIVATE GATEWAY_NO_ALLOC_TMP="${CMAKE_CURRENT_BINARY_DIR}")
gtest_discover_tests(gateway_no_alloc_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

# The frame parser's tests and fuzz alone (no DDS, no processes), for the sanitizer build
# (scripts/sanitize.sh); the normal build runs them inside gateway_tests.
if(FORESIGHT_SANITIZE)
  add_executable(protocol_fuzz_tests protocol_test.cpp)
  target_link_libraries(protocol_fuzz_tests PRIVATE foresight_protocol GTest::gtest_main foresight_warnings)
  target_include_directories(protocol_fuzz_tests PRIVATE ${CMAKE_SOURCE_DIR}/gateway)
  gtest_discover_tests(protocol_fuzz_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()
