# Controller tests (unit facts and closed-loop facts against the measures) and the tuning tool.
add_executable(mpc_tests predictor_test.cpp model_views_test.cpp controllers_test.cpp closed_loop_test.cpp wall_estimator_test.cpp nlp_test.cpp)
target_link_libraries(mpc_tests PRIVATE foresight_test_fixtures GTest::gtest GTest::gtest_main foresight_warnings)
gtest_discover_tests(mpc_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# The allocation test replaces the global operator new, so it is an executable of its own.
add_executable(mpc_alloc_tests alloc_test.cpp)
target_link_libraries(mpc_alloc_tests PRIVATE foresight_test_fixtures GTest::gtest foresight_warnings)
gtest_discover_tests(mpc_alloc_tests DISCOVERY_TIMEOUT 60)

add_executable(mpc_tune tune_main.cpp)
target_link_libraries(mpc_tune PRIVATE foresight_test_fixtures CLI11::CLI11 foresight_warnings)

# The NLP as a controller, its optimality gap and the thesis's shooting method (mpc/nlp_controller.h,
# mpc/optimality.h, mpc/shooting.h).
add_executable(nlp_tests nlp_controller_test.cpp optimality_test.cpp shooting_test.cpp)
target_link_libraries(nlp_tests PRIVATE foresight_test_fixtures GTest::gtest GTest::gtest_main foresight_warnings)
gtest_discover_tests(nlp_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
