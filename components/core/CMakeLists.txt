# Pure pieces (no DDS): the configuration engine (merge, check, print), the Cyclone XML of a
# DdsConfig, progress, where the program's data files are (data_paths.h), real-time settings of a
# process (realtime.h), the lock of a DDS domain id (domain_lock.h).
add_library(foresight_core STATIC config.cpp cyclone.cpp data_paths.cpp domain_lock.cpp progress.cpp realtime.cpp)
target_include_directories(foresight_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# Data lookup (data_paths.h): the program of this build tree may also read the source tree's data.
target_compile_definitions(foresight_core PRIVATE FORESIGHT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  FORESIGHT_BUILD_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
target_link_libraries(foresight_core PUBLIC foresight_measures foresight_config_proto nlohmann_json::nlohmann_json
  PRIVATE foresight_warnings)
