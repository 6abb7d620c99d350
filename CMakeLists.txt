# pcube: isosurfaces of volume data with the C1 quadratic B-spline parametric cubes of
# Mora, Jessel and Caubet (Eurographics 2001). Layers: core (types, filter math, scalar
# reference, octree, camera, file formats), parallel (oneTBB tiles), tools (CLI).
cmake_minimum_required(VERSION 3.25)
project(pcube VERSION 0.1.0 DESCRIPTION "Parametric-cube isosurface renderer" LANGUAGES CXX)

option(PCUBE_BUILD_TOOLS "Build the pcube command-line program" ON)
option(PCUBE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PCUBE_BUILD_BENCH "Build the Google Benchmark programs" OFF)
option(PCUBE_FUZZ "Build the libFuzzer programs (clang; preset fuzz)" OFF)
option(PCUBE_MPI "Build pcube_mpi, the distributed renderer (when MPI is found)" ON)
option(PCUBE_DCHECKS "Check core's and simd's internal invariants (PCUBE_DCHECK) in this build" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()
# Every executable of every preset lands in build/<preset>/bin.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)

find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
find_package(TBB CONFIG REQUIRED)

if(PCUBE_DCHECKS)
  add_compile_definitions(PCUBE_DCHECKS)  # this build's targets only: not exported to consumers
endif()

include(GNUInstallDirs)
add_subdirectory(core)
add_subdirectory(simd)
add_subdirectory(parallel)

# Umbrella target: what the CLI, tests, benchmarks and outside projects link.
add_library(pcube INTERFACE)
add_library(pcube::pcube ALIAS pcube)
target_link_libraries(pcube INTERFACE pcube_core pcube_simd pcube_parallel)
set_target_properties(pcube PROPERTIES EXPORT_NAME pcube)

if(PCUBE_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(PCUBE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PCUBE_BUILD_BENCH)
  add_subdirectory(bench)
endif()

include(cmake/install-rules.cmake)
