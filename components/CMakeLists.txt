# What every process shares: the layer over Cyclone, the configuration engine, runtime, measures,
# launcher. The bottom folder: it includes no other folder of the tree (tests/layering).

# Pure pieces (no DDS): the configuration engine (merge, check, print), measures, progress, where the
# program's data files are (data_paths.h), real-time settings of a process (realtime.h).
add_library(foresight_core STATIC config.cpp cyclone.cpp data_paths.cpp measures.cpp progress.cpp realtime.cpp)
target_include_directories(foresight_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# Data lookup (data_paths.h): the program of this build tree may also read the source tree's data.
target_compile_definitions(foresight_core PRIVATE FORESIGHT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  FORESIGHT_BUILD_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
target_link_libraries(foresight_core PUBLIC foresight_config_proto nlohmann_json::nlohmann_json
  PRIVATE foresight_warnings)

# The component framework (pure: ports, step engine, plant seam, in-memory transport; no DDS calls).
add_library(foresight_component STATIC component.cpp memory.cpp plant_interface.cpp series.cpp)
target_include_directories(foresight_component PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(foresight_component PUBLIC foresight_topics foresight_core PRIVATE foresight_warnings)

# The DDS layer, the component runtime and the drivers (any component, any plant, over DDS).
add_library(foresight_dds STATIC dds.cpp runtime.cpp driver.cpp plant_driver.cpp)
target_include_directories(foresight_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(foresight_dds PUBLIC foresight_component foresight_topics CycloneDDS::ddsc foresight_core
  foresight_security PRIVATE foresight_warnings)

# DDS Security: the authority, identities, governance and permissions (OpenSSL), and the Cyclone
# <Security> element that loads Cyclone's plugins with them.
find_package(OpenSSL REQUIRED)
add_library(foresight_security STATIC security.cpp)
target_include_directories(foresight_security PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(foresight_security PUBLIC CycloneDDS::ddsc PRIVATE OpenSSL::Crypto ${CMAKE_DL_LIBS} foresight_warnings)

# The launcher: components as separate processes.
add_library(foresight_launcher STATIC launcher.cpp launch_config.cpp)
target_link_libraries(foresight_launcher PUBLIC foresight_dds PRIVATE foresight_warnings)
