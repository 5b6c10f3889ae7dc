# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.25)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

project(plume VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(PLUME_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PLUME_WERROR "Treat warnings as errors" OFF)
set(PLUME_SANITIZE "" CACHE STRING "Sanitizer: address, undefined, thread or empty")
set_property(CACHE PLUME_SANITIZE PROPERTY STRINGS "" address undefined thread)

include(cmake/PlumeWarnings.cmake)
include(cmake/PlumeSanitize.cmake)

find_package(HDF5 REQUIRED COMPONENTS C)
find_package(TBB CONFIG REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
# OpenVDB ships only a find module, whose own FindTBB clashes with oneTBB's config: TBB first
# (above), then the module folder. It sets BUILD_SHARED_LIBS ON; we reset it below.
list(APPEND CMAKE_MODULE_PATH "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB")
find_package(OpenVDB REQUIRED)
find_package(OpenCL REQUIRED)
find_package(OpenCLHeaders CONFIG)
find_package(OpenCLHeadersCpp CONFIG)
find_path(NANOVDB_INCLUDE_DIR nanovdb/NanoVDB.h REQUIRED)
find_package(nanoflann CONFIG)
# MPI for `mpirun plume bake` (docs/CLUSTER.md): on when found. Only tools/plume/MpiJob.cpp
# includes mpi.h; the build without it (-DPLUME_MPI=OFF) is kept working by the build_without_mpi
# test (tools/check-no-mpi.sh).
if(NOT DEFINED PLUME_MPI OR PLUME_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
endif()
option(PLUME_MPI "Build the MPI bake (mpirun plume bake), with Open MPI or another MPI" ${MPI_CXX_FOUND})
if(PLUME_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "PLUME_MPI is ON but no MPI was found (Debian: apt-get install openmpi-bin libopenmpi-dev)")
endif()
message(STATUS "plume: MPI bake ${PLUME_MPI}")

# Static libraries per module; nothing here is meant to be a shared object.
set(BUILD_SHARED_LIBS OFF)

add_subdirectory(core)
add_subdirectory(kernels)
add_subdirectory(ingest)
add_subdirectory(cache)
add_subdirectory(render)
add_subdirectory(tools)

if(PLUME_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
