# Third-party packages, all from Debian (toolchain/install-deps installs them, for both arches).
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(ZLIB REQUIRED)
pkg_check_modules(LIBSERIALPORT REQUIRED IMPORTED_TARGET libserialport)
pkg_check_modules(TOMLPLUSPLUS REQUIRED IMPORTED_TARGET tomlplusplus)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)

# The live view's WebSocket stack, header-only (Debian: libwebsocketpp-dev, libasio-dev,
# nlohmann-json3-dev; the headers are the same for both arches). websocketpp 0.8.2 does not
# compile as C++20, so only daemon/liveview/ws_transport.cc includes it, built as C++17.
find_path(WEBSOCKETPP_INCLUDE_DIR websocketpp/server.hpp REQUIRED)
find_path(ASIO_INCLUDE_DIR asio.hpp REQUIRED)
find_path(NLOHMANN_JSON_INCLUDE_DIR nlohmann/json.hpp REQUIRED)
add_library(doa_websocketpp INTERFACE)
target_include_directories(doa_websocketpp SYSTEM INTERFACE ${WEBSOCKETPP_INCLUDE_DIR}
                                                           ${ASIO_INCLUDE_DIR})
target_compile_definitions(doa_websocketpp INTERFACE ASIO_STANDALONE)
add_library(doa_nlohmann_json INTERFACE)
target_include_directories(doa_nlohmann_json SYSTEM INTERFACE ${NLOHMANN_JSON_INCLUDE_DIR})

if(DOA_BUILD_TESTS)
  find_package(GTest REQUIRED)
else()
  # Test-support libraries may still be declared (not built) in builds without tests, e.g. fuzz.
  find_package(GTest QUIET)
endif()
if(DOA_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# libtorch (Debian libtorch-dev, CPU) only for the trainer and the golden generator; never in
# the daemon. Not available for the cross build.
set(DOA_HAVE_TORCH OFF)
if(DOA_BUILD_TRAINER AND NOT CMAKE_CROSSCOMPILING)
  find_package(Torch QUIET)
  if(Torch_FOUND)
    set(DOA_HAVE_TORCH ON)
  else()
    message(STATUS "libtorch not found: trainer and golden generator are not built")
  endif()
endif()

# The checkout's path is compiled into common/source_paths.cc only (doa::SourceDirectory()), not
# defined for every file: object files then do not depend on where the clone is, and ccache
# reuses them across clones (CI builds a fresh clone each time).
