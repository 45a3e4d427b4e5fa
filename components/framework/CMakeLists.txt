# The component framework (pure: ports, step engine, plant seam, in-memory transport, the life cycle
# and the end of a run; no DDS calls).
add_library(foresight_component STATIC component.cpp memory.cpp plant_interface.cpp run_end.cpp)
target_include_directories(foresight_component PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(foresight_component PUBLIC foresight_topics foresight_core PRIVATE foresight_warnings)
