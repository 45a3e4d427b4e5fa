# The measures of a run (docs/design.md §6) and the per-step series of a run they are computed from.
# Pure: no DDS, no files, no clock.
add_library(foresight_measures STATIC measures.cpp series.cpp)
target_include_directories(foresight_measures PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(foresight_measures PUBLIC foresight_topics PRIVATE foresight_warnings)
