# doa-slam: 2D lidar SLAM daemon (GMapping-style RBPF + learned degeneracy factor) for Cortex-A72.
cmake_minimum_required(VERSION 3.25)
project(doa_slam VERSION 0.1.0 DESCRIPTION "2D lidar SLAM with a PPO-trained degeneracy agent"
        LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

option(DOA_WERROR "Treat compiler warnings as errors (CI sets this)" OFF)
option(DOA_BUILD_TESTS "Build the GoogleTest unit and integration tests" ON)
option(DOA_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)
option(DOA_BUILD_TRAINER "Build the libtorch PPO trainer and golden generator (native only)" ON)
option(DOA_BUILD_FUZZERS "Build the libFuzzer targets (needs clang; the fuzz preset)" OFF)

# No fused multiply-add contraction: GCC contracts a*b + c into one FMA by default in C++ on
# aarch64 but not on x86-64, which would make the filter's float arithmetic (slam/score_kernel.h)
# and the float network differ between the host and the board.
add_compile_options(-ffp-contract=off)

include(DoaWarnings)
include(DoaTargets)
include(DoaEmbed)
include(DoaDependencies)

if(DOA_BUILD_TESTS)
  enable_testing()
endif()

# One folder per concept; each folder's CMakeLists.txt declares its own targets.
foreach(dir common drivers mcap slam nn sim daemon tools tests bench)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt")
    add_subdirectory(${dir})
  endif()
endforeach()

include(DoaPackaging OPTIONAL)
