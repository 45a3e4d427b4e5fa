add_executable(e2e_tests e2e_test.cpp run_safety_test.cpp)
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
