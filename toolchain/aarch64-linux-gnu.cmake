# Cross build for the robot's Cortex-A72 (Raspberry Pi 4 class) with Debian's cross compiler
# (crossbuild-essential-arm64) and the multiarch :arm64 -dev packages under /usr/lib/aarch64-linux-gnu.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_C_FLAGS_INIT "-mcpu=cortex-a72")
set(CMAKE_CXX_FLAGS_INIT "-mcpu=cortex-a72")

# Multiarch layout: headers are shared in /usr/include, libraries live in the triplet directory.
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
set(CMAKE_PREFIX_PATH /usr/lib/aarch64-linux-gnu/cmake)

# pkg-config must see the arm64 .pc files, not the host's.
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")

# ctest runs the cross-built tests in user-mode emulation. The loader and libc must come from
# one glibc build: with -L /usr/aarch64-linux-gnu the loader is libc6-arm64-cross's while
# ld.so.cache hands out libc6:arm64's libc.so.6 (a different Debian revision), and every
# pthread_create then spins forever. -L / uses the multiarch :arm64 set (loader, libc, gtest)
# consistently.
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64;-L;/)
