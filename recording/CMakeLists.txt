# Recordings (issue 5): the MCAP library (pure, files only), the recorder process and the tools
# that read recordings (info, recover, measure, export, replay, plot, view). Entry points of the
# subcommands: commands.h.
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)

add_library(foresight_mcap STATIC mcap_records.cpp mcap_compression.cpp mcap_writer.cpp mcap_reader.cpp
  mcap_recover.cpp)
target_include_directories(foresight_mcap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(foresight_mcap PRIVATE PkgConfig::ZSTD PkgConfig::LZ4 foresight_warnings)

# The recorder's configuration (default and checks).
add_library(foresight_recorder_config STATIC recorder_config.cpp)
target_include_directories(foresight_recorder_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(foresight_recorder_config PUBLIC foresight_core PRIVATE foresight_warnings)

add_library(foresight_recorder STATIC recording.cpp topic_fields.cpp recorder_node.cpp
  recording_tools.cpp csv_export.cpp plots.cpp viewer.cpp
  info_cmd.cpp recover_cmd.cpp measure_cmd.cpp export_cmd.cpp replay_cmd.cpp plot_cmd.cpp view_cmd.cpp)
# PUBLIC source root: programs include "recording/commands.h".
target_include_directories(foresight_recorder PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR})
target_compile_definitions(foresight_recorder PRIVATE
  FORESIGHT_RECORDER_VERSION="${FORESIGHT_VERSION}-${FORESIGHT_GIT}")
# The recording tools read a recorded PlantConfig (plant/plant_config.h): recording/ sits above plant/.
target_link_libraries(foresight_recorder PUBLIC foresight_mcap foresight_dds foresight_recorder_config foresight_arm
  CLI11::CLI11 PRIVATE foresight_warnings)
