# Project-wide warning set: every doa target links doa::warnings privately.
add_library(doa_warnings INTERFACE)
add_library(doa::warnings ALIAS doa_warnings)
target_compile_options(doa_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Wsign-conversion -Wnon-virtual-dtor
  -Wold-style-cast -Wcast-align -Wnull-dereference -Wdouble-promotion -Wformat=2
  # GCC 12 at -O3 (the aarch64 Release preset) flags std::string concatenation in libstdc++
  # with a false -Wrestrict (GCC bug 105651); common/atomic_file.cc trips it.
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict>
  $<$<BOOL:${DOA_WERROR}>:-Werror>)
