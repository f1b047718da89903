# Third-party packages, all from Debian (toolchain/install-deps installs them, for both arches).
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(ZLIB REQUIRED)
pkg_check_modules(LIBSERIALPORT REQUIRED IMPORTED_TARGET libserialport)
pkg_check_modules(TOMLPLUSPLUS REQUIRED IMPORTED_TARGET tomlplusplus)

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
