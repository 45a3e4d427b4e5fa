# Tests of the estimators (estimator/): filters, force bias/filter/contact, RLS. (The identification
# experiment composes several libraries: tests/apps.)
add_executable(estimator_tests filters_test.cpp force_test.cpp rls_test.cpp)
target_include_directories(estimator_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(estimator_tests PRIVATE foresight_estimator foresight_core GTest::gtest_main foresight_warnings)
include(GoogleTest)
gtest_discover_tests(estimator_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
