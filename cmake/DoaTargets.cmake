# Helpers so that each folder's CMakeLists.txt stays a few lines long.
#
#   doa_library(NAME doa_m10p SOURCES a.cc b.cc DEPS doa::common PUBLIC_DEPS ...)
#   doa_executable(NAME doa-inspect SOURCES main.cc DEPS ...)
#   doa_test(NAME m10p_parser_test SOURCES parser_test.cc DEPS doa_m10p [LABELS unit])
#   doa_benchmark(NAME m10p_bench SOURCES bench.cc DEPS doa_m10p)
#   doa_fuzzer(NAME m10p_parser_fuzz SOURCES fuzz.cc DEPS doa_m10p)
# Libraries get an alias doa::<name without doa_ prefix>.

function(doa_library)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS;PUBLIC_DEPS" ${ARGN})
  add_library(${ARG_NAME} STATIC ${ARG_SOURCES})
  string(REGEX REPLACE "^doa_" "" short ${ARG_NAME})
  add_library(doa::${short} ALIAS ${ARG_NAME})
  target_include_directories(${ARG_NAME} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${ARG_NAME} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE doa::warnings ${ARG_DEPS})
endfunction()

function(doa_executable)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_include_directories(${ARG_NAME} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${ARG_NAME} PRIVATE doa::warnings ${ARG_DEPS})
  set_target_properties(${ARG_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endfunction()

# Unit/integration test: one GoogleTest binary registered with CTest; the cross build runs it
# through CMAKE_CROSSCOMPILING_EMULATOR (qemu-aarch64) automatically.
function(doa_test)
  if(NOT DOA_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "NAME;TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_include_directories(${ARG_NAME} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${ARG_NAME} PRIVATE doa::warnings ${ARG_DEPS} GTest::gtest GTest::gmock
                                            GTest::gtest_main)
  set_target_properties(${ARG_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  # One CTest entry per binary (not per case): under qemu-aarch64 each process start costs
  # ~0.2 s, so per-case registration would dominate the cross test stage. The JUnit XML lets
  # tools/test-summary count the individual cases.
  add_test(NAME ${ARG_NAME}
           COMMAND ${ARG_NAME} --gtest_output=xml:${PROJECT_BINARY_DIR}/test-results/${ARG_NAME}.xml
           WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  set_tests_properties(${ARG_NAME} PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT})
endfunction()

function(doa_benchmark)
  if(NOT DOA_BUILD_BENCHMARKS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_include_directories(${ARG_NAME} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${ARG_NAME} PRIVATE doa::warnings ${ARG_DEPS} benchmark::benchmark)
  set_target_properties(${ARG_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endfunction()

# libFuzzer target (fuzz preset only: clang with -fsanitize=fuzzer-no-link on every target).
function(doa_fuzzer)
  if(NOT DOA_BUILD_FUZZERS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_include_directories(${ARG_NAME} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${ARG_NAME} PRIVATE doa::warnings ${ARG_DEPS})
  target_link_options(${ARG_NAME} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${ARG_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  if(NOT TARGET fuzzers)
    add_custom_target(fuzzers)
  endif()
  add_dependencies(fuzzers ${ARG_NAME})
endfunction()

# Adds every immediate subfolder of the current source folder that has a CMakeLists.txt.
function(doa_add_subdirectories)
  file(GLOB children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} *)
  list(SORT children)
  foreach(child IN LISTS children)
    if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${child}
       AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${child}/CMakeLists.txt)
      add_subdirectory(${child})
    endif()
  endforeach()
endfunction()
