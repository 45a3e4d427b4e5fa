# DDS topic types (idlc, C binding) and the configuration schema (protobuf).
idlc_generate(TARGET foresight_topics FILES ${CMAKE_CURRENT_SOURCE_DIR}/foresight.idl WARNINGS no-implicit-extensibility)

protobuf_generate_cpp(CONFIG_SRCS CONFIG_HDRS ${CMAKE_CURRENT_SOURCE_DIR}/config.proto)
add_library(foresight_config_proto STATIC ${CONFIG_SRCS} ${CONFIG_HDRS})
target_link_libraries(foresight_config_proto PUBLIC protobuf::libprotobuf)
target_include_directories(foresight_config_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})

# The IDL text is embedded so that recordings can carry their schemas (MCAP channel schemas).
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/foresight.idl FORESIGHT_IDL_TEXT)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/idl_text.h.in ${CMAKE_CURRENT_BINARY_DIR}/foresight_idl_text.h @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/foresight.idl)
