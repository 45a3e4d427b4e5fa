include(GoogleTest)
add_subdirectory(core)
add_subdirectory(e2e)

add_subdirectory(components)
add_subdirectory(fixtures)
add_subdirectory(mpc)
add_subdirectory(estimator)
add_subdirectory(plant)
