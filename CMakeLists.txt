cmake_minimum_required(VERSION 3.20)
project(feathers VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Feathers for RenderMan: feather_detail procedural DSO and RIB generator")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(FEATHERS_BUILD_TESTS "Build the test suite" ON)
option(FEATHERS_BUILD_BENCHMARKS "Build the benchmarks (needs Google Benchmark)" OFF)
option(FEATHERS_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (needs clang++)" OFF)
option(FEATHERS_BUILD_PYTHON "Build the Python package (on when pybind11 is found)" ON)

include(GNUInstallDirs)
include(cmake/FeathersDependencies.cmake)

# Warnings, carried by an INTERFACE target so that every project target opts in.
add_library(feathers_warnings INTERFACE)
target_compile_options(feathers_warnings INTERFACE
  $<$<COMPILE_LANG_AND_ID:CXX,GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor>
  $<$<COMPILE_LANG_AND_ID:C,GNU,Clang>:-Wall -Wextra -Wpedantic>)

add_subdirectory(core)
add_subdirectory(ri)
add_subdirectory(dso)
add_subdirectory(runprogram)
add_subdirectory(pattern)
add_subdirectory(io)
add_subdirectory(solvers)
add_subdirectory(frames)
add_subdirectory(preview)
add_subdirectory(programs)
add_subdirectory(examples)
add_subdirectory(shaders)
if(FEATHERS_PYTHON)
  add_subdirectory(python)
endif()

if(FEATHERS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FEATHERS_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(FEATHERS_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

include(cmake/FeathersInstall.cmake)
