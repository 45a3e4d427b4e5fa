# Documents name only paths that exist (issue 23): README.md, CONTRIBUTING.md, every other Markdown
# file and the headers of launch/*.textproto; the rule of what counts as a path is in the test.
add_executable(doc_paths_tests doc_paths_test.cpp)
target_link_libraries(doc_paths_tests PRIVATE GTest::gtest_main foresight_warnings)
target_compile_definitions(doc_paths_tests PRIVATE FORESIGHT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(doc_paths_tests DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)
