# The hardware gateway (not built yet). Its configuration lives here already.
add_library(foresight_gateway_config STATIC gateway_config.cpp)
target_include_directories(foresight_gateway_config PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(foresight_gateway_config PUBLIC foresight_core PRIVATE foresight_warnings)
