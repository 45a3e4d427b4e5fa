# The launcher: components as separate processes, on one host or several.
add_library(foresight_launcher STATIC launcher.cpp launch_config.cpp)
target_include_directories(foresight_launcher PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(foresight_launcher PUBLIC foresight_dds PRIVATE foresight_warnings)
