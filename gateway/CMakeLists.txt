# The hardware gateway: wire protocol (pure), the emulator of the robot, and the gateway behind the
# plant seam. gateway/ may include components/ and plant/ only (tests/layering).
add_library(foresight_gateway_config STATIC gateway_config.cpp)
target_include_directories(foresight_gateway_config PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(foresight_gateway_config PUBLIC foresight_core foresight_arm PRIVATE foresight_warnings)

# Frames, CRC-32, the frames' HMAC-SHA256 (pure: no sockets; libcrypto's SHA-256).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
add_library(foresight_protocol STATIC protocol.cpp frame_mac.cpp)
target_include_directories(foresight_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(foresight_protocol PRIVATE OpenSSL::Crypto foresight_warnings)

# Gateway and emulator (UDP on 127.0.0.1; no DDS).
add_library(foresight_gateway STATIC gateway.cpp emulator.cpp udp.cpp)
target_include_directories(foresight_gateway PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR})
target_link_libraries(foresight_gateway PUBLIC foresight_protocol foresight_plant foresight_component foresight_dds
  foresight_gateway_config PRIVATE foresight_warnings)

# The gateway and emulator processes.
add_library(foresight_gateway_node STATIC gateway_node.cpp emulator_node.cpp)
target_link_libraries(foresight_gateway_node PUBLIC foresight_gateway foresight_dds CLI11::CLI11 PRIVATE foresight_warnings)
