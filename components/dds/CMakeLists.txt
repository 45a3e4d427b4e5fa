# The DDS layer (RAII handles over the Cyclone C API, QoS profiles), the component runtime and the
# drivers (any component, any plant, over DDS).
add_library(foresight_dds STATIC dds.cpp runtime.cpp driver.cpp plant_driver.cpp composed.cpp)
target_include_directories(foresight_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(foresight_dds PUBLIC foresight_component foresight_topics CycloneDDS::ddsc foresight_core
  foresight_security PRIVATE foresight_warnings)
