cmake_minimum_required(VERSION 3.22)
# C: FindMPI's C component (Debian's PCL -> VTK::mpi needs MPI::MPI_C) only works with C enabled.
project(tipgrasp VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TIPGRASP_WERROR "Treat warnings as errors" OFF)
option(TIPGRASP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TIPGRASP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TIPGRASP_BUILD_BENCH "Build the Google Benchmark harness" ON)
option(TIPGRASP_TEST_KDL "Test kinematics against Orocos KDL (kdl_parser)" ON)
option(TIPGRASP_FUZZ "Build the libFuzzer targets (fuzz/; clang only, with TIPGRASP_SANITIZE)" OFF)

# Debian's ROS-flavoured CMake configs (kdl_parser) run the python3 they find; pyenv's has none of Debian's modules.
if(EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Debian's python3")
endif()

# One flag set for everything (no -march=native: Debian's PCL is built for baseline x86-64; docs/design.md "Dependencies").
add_library(tipgrasp_warnings INTERFACE)
target_compile_options(tipgrasp_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(TIPGRASP_WERROR)
  target_compile_options(tipgrasp_warnings INTERFACE -Werror)
endif()
if(TIPGRASP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # PCL + ASan crash in Eigen::aligned_free without this (docs/design.md "Dependencies").
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
if(TIPGRASP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR NOT TIPGRASP_SANITIZE)
    message(FATAL_ERROR "TIPGRASP_FUZZ needs clang (CMAKE_CXX_COMPILER=clang++-14) and TIPGRASP_SANITIZE=ON; "
                        "got ${CMAKE_CXX_COMPILER_ID}, TIPGRASP_SANITIZE=${TIPGRASP_SANITIZE}")
  endif()
endif()
# The parsers' translation units, the ones a user's file reaches: with TIPGRASP_FUZZ compiled with libFuzzer's
# coverage (-fsanitize=fuzzer-no-link) so that their branches guide the fuzzer (docs/fuzzing.md). The rest of
# the tree is not: with coverage everywhere the sanitizer build's tests ran about 2.5 times slower.
# (Without the precompiled headers, which are compiled without the coverage flag.)
function(tipgrasp_fuzzed_sources)
  if(TIPGRASP_FUZZ)
    set_source_files_properties(${ARGN} PROPERTIES COMPILE_OPTIONS -fsanitize=fuzzer-no-link
                                                   SKIP_PRECOMPILE_HEADERS ON)
  endif()
endfunction()

# Precompiled headers: the standard library, Eigen and nlohmann/json that nearly every translation unit parses
# (GoogleTest too in the tests), compiled once per target instead of once per file
# (bench/results/2026-12-24-precompiled-headers). tipgrasp_precompile(<target> [extra headers...]) on targets
# of three or more files.
option(TIPGRASP_PCH "Precompile the common heavy headers" ON)
set(TIPGRASP_PCH_HEADERS <algorithm> <cmath> <cstdint> <filesystem> <functional> <map> <memory> <optional>
    <string> <string_view> <vector> <Eigen/Dense> <nlohmann/json.hpp>)
# GCC 12 reports its known false -Warray-bounds, -Wstringop-overflow and -Wrestrict inside libstdc++'s string
# code (char_traits.h) once the standard headers come from a precompiled header: the PCH loses their
# system-header status, which hides them otherwise (the same files compile clean without it). Those three
# are off in GCC's PCH targets; clang's sanitizer build checks every access at run time.
function(tipgrasp_precompile target)
  if(TIPGRASP_PCH)
    target_precompile_headers(${target} PRIVATE ${TIPGRASP_PCH_HEADERS} ${ARGN})
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      target_compile_options(${target} PRIVATE -Wno-array-bounds -Wno-stringop-overflow -Wno-restrict)
    endif()
  endif()
endfunction()

# Where the bundled data lives; overridable at run time with TIPGRASP_DATA_DIR.
set(TIPGRASP_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/datasets" CACHE PATH "Bundled data directory")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.11 REQUIRED)

add_subdirectory(core)
add_subdirectory(kinematics)
add_subdirectory(grasping)
add_subdirectory(learning)
add_subdirectory(perception)
add_subdirectory(robot_io)
add_subdirectory(apps)
add_subdirectory(examples)

if(TIPGRASP_BUILD_TESTS OR TIPGRASP_BUILD_BENCH)
  add_subdirectory(tests/support)
endif()
if(TIPGRASP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TIPGRASP_FUZZ)
  enable_testing()
  add_subdirectory(fuzz)
endif()
if(TIPGRASP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
