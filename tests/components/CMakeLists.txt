# Tests of components/: the MCAP library, the recorder and the recording tools (issue 5).
add_executable(components_tests mcap_test.cpp)
target_link_libraries(components_tests PRIVATE foresight_mcap GTest::gtest_main foresight_warnings)
if(TARGET foresight_recorder)
  target_sources(components_tests PRIVATE recording_test.cpp)
  find_package(ZLIB REQUIRED)
  target_link_libraries(components_tests PRIVATE foresight_recorder ZLIB::ZLIB)
  target_compile_definitions(components_tests PRIVATE
    FORESIGHT_BIN="$<TARGET_FILE:foresight>"
    FORESIGHT_MCAP_JS_DIR="${CMAKE_SOURCE_DIR}/tests/mcap_js")
endif()
include(GoogleTest)
gtest_discover_tests(components_tests DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300)

if(TARGET benchmark::benchmark)
  add_executable(bench_recorder bench_recorder.cpp)
  target_link_libraries(bench_recorder PRIVATE foresight_mcap benchmark::benchmark foresight_warnings)
endif()
