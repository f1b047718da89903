# Project-wide warning set: every doa target links doa::warnings privately.
add_library(doa_warnings INTERFACE)
add_library(doa::warnings ALIAS doa_warnings)
target_compile_options(doa_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Wsign-conversion -Wnon-virtual-dtor
  -Wold-style-cast -Wcast-align -Wnull-dereference -Wdouble-promotion -Wformat=2
  $<$<BOOL:${DOA_WERROR}>:-Werror>)
