# DDS Security: the authority, identities, governance and permissions (OpenSSL), and the Cyclone
# <Security> element that loads Cyclone's plugins with them.
find_package(OpenSSL REQUIRED)
add_library(foresight_security STATIC security.cpp)
target_include_directories(foresight_security PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(foresight_security PUBLIC CycloneDDS::ddsc PRIVATE OpenSSL::Crypto ${CMAKE_DL_LIBS} foresight_warnings)
