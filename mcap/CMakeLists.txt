# MCAP files (mcap.dev): the container format (doa_mcap: writer, streaming reader, zstd), and
# this project's recordings in it (doa_mcap_robot: the lidar and CAN channels, replay sources
# for the drivers, the replay-folder converter; doa_mcap_offline: scans with odometry for
# doa-offline). README.md beside this file.
doa_library(NAME doa_mcap
  SOURCES mcap_writer.cc mcap_reader.cc reader_input.cc compression.cc
  PUBLIC_DEPS doa::common ZLIB::ZLIB
  DEPS PkgConfig::ZSTD)

# Foxglove's JSON schemas (mcap/schemas/, from @foxglove/schemas) and doa-slam's own, compiled in.
doa_library(NAME doa_mcap_robot
  SOURCES robot_log.cc foxglove_json.cc mcap_replay_sources.cc folder_to_mcap.cc
  PUBLIC_DEPS doa::mcap doa::m10p doa::can_odom
  DEPS doa_nlohmann_json)
file(GLOB DOA_SCHEMA_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/schemas/*.json)
doa_embed_files(TARGET doa_mcap_robot OUTPUT schema_files.cc FUNCTION doa::mcap::EmbeddedSchemaFiles
  FILES ${DOA_SCHEMA_FILES})

doa_library(NAME doa_mcap_offline SOURCES mcap_log_reader.cc
  PUBLIC_DEPS doa::mcap_robot doa::sim)
