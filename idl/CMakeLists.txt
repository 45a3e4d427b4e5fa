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

# The bounds of the IDL's sequences, read from the IDL (the one place they are stated) into
# foresight_bounds.h: the Reference's horizon and the NlpSolution's five sequences (one bound).
string(REGEX MATCH "sequence<ReferenceSample, *([0-9]+)> *horizon" found "${FORESIGHT_IDL_TEXT}")
if(NOT found)
  message(FATAL_ERROR "idl/foresight.idl: no 'sequence<ReferenceSample, N> horizon' in Reference")
endif()
set(FORESIGHT_REFERENCE_HORIZON_MAX ${CMAKE_MATCH_1})
set(FORESIGHT_NLP_SOLUTION_MAX "")
foreach(field tau1_nm tau2_nm tip_x_m tip_y_m force_n)
  string(REGEX MATCH "sequence<double, *([0-9]+)> *${field};" found "${FORESIGHT_IDL_TEXT}")
  if(NOT found)
    message(FATAL_ERROR "idl/foresight.idl: no 'sequence<double, N> ${field};' in NlpSolution")
  endif()
  if(FORESIGHT_NLP_SOLUTION_MAX AND NOT FORESIGHT_NLP_SOLUTION_MAX EQUAL CMAKE_MATCH_1)
    message(FATAL_ERROR "idl/foresight.idl: NlpSolution's sequences must share one bound (${field}: ${CMAKE_MATCH_1}, "
      "the others ${FORESIGHT_NLP_SOLUTION_MAX})")
  endif()
  set(FORESIGHT_NLP_SOLUTION_MAX ${CMAKE_MATCH_1})
endforeach()
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/bounds.h.in ${CMAKE_CURRENT_BINARY_DIR}/foresight_bounds.h @ONLY)
