include(GoogleTest)
add_subdirectory(core)

add_subdirectory(components)
add_subdirectory(fixtures)
add_subdirectory(mpc)
add_subdirectory(plant)
