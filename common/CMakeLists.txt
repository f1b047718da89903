doa_library(NAME doa_common SOURCES atomic_file.cc tum_trajectory.cc source_paths.cc comma_list.cc)
# Only this file is compiled with the checkout's path (common/source_paths.h says why).
set_source_files_properties(source_paths.cc PROPERTIES
  COMPILE_DEFINITIONS "DOA_SOURCE_DIR_PATH=\"${CMAKE_SOURCE_DIR}\"")

# The command-line parser of every tool (CLI11, header-only: /usr/include/CLI).
doa_library(NAME doa_command_line SOURCES command_line.cc)
