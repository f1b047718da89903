doa_library(NAME doa_carmen SOURCES carmen_reader.cc DEPS fmt::fmt ZLIB::ZLIB PUBLIC_DEPS doa::common)
