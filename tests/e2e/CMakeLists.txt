add_executable(e2e_tests e2e_test.cpp run_safety_test.cpp arms_test.cpp relaunch_test.cpp compose_test.cpp
  run_ports_test.cpp domains_test.cpp run_reasons_test.cpp)
target_link_libraries(e2e_tests PRIVATE GTest::gtest_main foresight_warnings)
target_include_directories(e2e_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(e2e_tests PRIVATE FORESIGHT_BIN="$<TARGET_FILE:foresight>")
add_dependencies(e2e_tests foresight)
gtest_discover_tests(e2e_tests PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)

# The in-process loop against the process pipeline: bit-identical commands.
add_executable(inprocess_identity_tests inprocess_identity_test.cpp)
target_link_libraries(inprocess_identity_tests PRIVATE foresight_test_fixtures GTest::gtest_main foresight_warnings)
target_include_directories(inprocess_identity_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(inprocess_identity_tests PRIVATE FORESIGHT_BIN="$<TARGET_FILE:foresight>")
add_dependencies(inprocess_identity_tests foresight)
gtest_discover_tests(inprocess_identity_tests PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)

# One launch file over two hosts made of network namespaces and a veth pair (root; skipped without).
add_executable(two_host_tests two_host_test.cpp)
target_link_libraries(two_host_tests PRIVATE GTest::gtest_main foresight_warnings)
target_include_directories(two_host_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(two_host_tests PRIVATE FORESIGHT_BIN="$<TARGET_FILE:foresight>"
  FORESIGHT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(two_host_tests foresight)
gtest_discover_tests(two_host_tests PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE LABELS netns)

# The checks and per-host DDS settings of a launch file over several machines (nothing started).
add_executable(launch_hosts_tests launch_hosts_test.cpp)
target_link_libraries(launch_hosts_tests PRIVATE foresight_launcher GTest::gtest_main foresight_warnings)
gtest_discover_tests(launch_hosts_tests PROPERTIES TIMEOUT 30)

# The launcher's watch of other hosts' components over a loopback DDS domain (several arms).
add_executable(host_watch_tests host_watch_test.cpp)
target_link_libraries(host_watch_tests PRIVATE foresight_launcher GTest::gtest_main foresight_warnings)
gtest_discover_tests(host_watch_tests PROPERTIES TIMEOUT 60)

# Supervision with real processes: a killed controller reported, torque safe, restart and reset (real time).
add_executable(supervise_tests supervise_test.cpp)
target_link_libraries(supervise_tests PRIVATE GTest::gtest_main foresight_warnings)
target_include_directories(supervise_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(supervise_tests PRIVATE FORESIGHT_BIN="$<TARGET_FILE:foresight>")
add_dependencies(supervise_tests foresight)
gtest_discover_tests(supervise_tests PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)

# The launcher's restart policy and status lines with small shell children.
add_executable(restart_policy_tests restart_policy_test.cpp)
target_link_libraries(restart_policy_tests PRIVATE foresight_launcher GTest::gtest_main foresight_warnings)
target_include_directories(restart_policy_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(restart_policy_tests PRIVATE FORESIGHT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(restart_policy_tests PROPERTIES TIMEOUT 60)

# The gateway's watchdog rides through a stopped controller and latches on a long stop (real time).
add_executable(ride_through_tests ride_through_test.cpp)
target_link_libraries(ride_through_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json foresight_warnings)
target_include_directories(ride_through_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(ride_through_tests PRIVATE FORESIGHT_BIN="$<TARGET_FILE:foresight>")
add_dependencies(ride_through_tests foresight)
gtest_discover_tests(ride_through_tests PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)

# Every shipped launch file (launch/) followed as its header says (real time where it says so).
add_executable(launch_examples_tests launch_examples_test.cpp)
target_link_libraries(launch_examples_tests PRIVATE GTest::gtest_main foresight_warnings)
target_include_directories(launch_examples_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(launch_examples_tests PRIVATE FORESIGHT_BIN="$<TARGET_FILE:foresight>"
  FORESIGHT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(launch_examples_tests foresight)
gtest_discover_tests(launch_examples_tests PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)
