doa_library(NAME doa_common SOURCES atomic_file.cc tum_trajectory.cc source_paths.cc comma_list.cc)
# Only this file is compiled with the checkout's path (common/source_paths.h says why).
set_source_files_properties(source_paths.cc PROPERTIES
  COMPILE_DEFINITIONS "DOA_SOURCE_DIR_PATH=\"${CMAKE_SOURCE_DIR}\"")

# The command-line parser of every tool (CLI11, header-only: /usr/include/CLI).
doa_library(NAME doa_command_line SOURCES command_line.cc)
# GCC 12 sees a possible null std::function inside CLI11's vector insert of a Validator
# (-Wnull-dereference, inlined from libstdc++, at -O2 on x86-64 and -O3 on aarch64): a false
# positive about inlined system code, which the system-header exemption does not cover.
set_source_files_properties(command_line.cc PROPERTIES COMPILE_OPTIONS "-Wno-null-dereference")
