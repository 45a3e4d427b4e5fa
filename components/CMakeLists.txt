# What every process shares: the layer over Cyclone, configuration, runtime, measures, launcher.
# Recordings (MCAP, the recorder and its tools) live in recording/.

# Pure pieces (no DDS): configuration, measures, progress.
add_library(foresight_core STATIC config.cpp cyclone.cpp measures.cpp progress.cpp)
target_include_directories(foresight_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(foresight_core PUBLIC foresight_config_proto nlohmann_json::nlohmann_json
  PRIVATE foresight_warnings)

# The DDS layer and the component runtime.
add_library(foresight_dds STATIC dds.cpp runtime.cpp series.cpp)
target_include_directories(foresight_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(foresight_dds PUBLIC foresight_topics CycloneDDS::ddsc foresight_core
  PRIVATE foresight_warnings)

# The launcher: components as separate processes.
add_library(foresight_launcher STATIC launcher.cpp)
target_link_libraries(foresight_launcher PUBLIC foresight_dds PRIVATE foresight_warnings)
