# SPDX-License-Identifier: MIT
add_subdirectory(demo)

add_executable(plume
  plume/main.cpp
  plume/InfoCommand.cpp
  plume/InfoQuery.cpp
  plume/DemoCommand.cpp
  plume/BakeCommand.cpp
  plume/BakeRun.cpp
  plume/ClusterBake.cpp
  plume/ClusterTiles.cpp
  plume/CacheCommand.cpp
  plume/BakeFlags.cpp
  plume/CameraFlags.cpp
  plume/PreviewFlags.cpp
  plume/SceneFlags.cpp
  plume/RenderCommand.cpp
  plume/Movie.cpp
  plume/OutputGuard.cpp
  plume/ViewCommand.cpp
  plume/PlayCommand.cpp
  plume/StepRange.cpp)
target_include_directories(plume PRIVATE plume)
target_link_libraries(plume PRIVATE plume::render plume::cache plume::demo plume::ingest CLI11::CLI11
  nlohmann_json::nlohmann_json TBB::tbb plume::warnings)
# The MPI transport of the cluster bake, a library of its own so that MPI's flags reach one file.
if(PLUME_MPI)
  add_library(plume_mpi_job STATIC plume/MpiJob.cpp)
  target_link_libraries(plume_mpi_job PRIVATE MPI::MPI_CXX plume::warnings)
  target_link_libraries(plume_mpi_job INTERFACE MPI::MPI_CXX)
else()
  add_library(plume_mpi_job STATIC plume/MpiJobOff.cpp)
  target_link_libraries(plume_mpi_job PRIVATE plume::warnings)
endif()
target_link_libraries(plume_mpi_job PRIVATE plume::core)  # plume/Error.h
target_link_libraries(plume PRIVATE plume_mpi_job)

add_executable(plume_accuracy_bake bench/accuracy_bake.cpp)
target_link_libraries(plume_accuracy_bake PRIVATE plume::cache plume::kernels plume::demo glm::glm CLI11::CLI11
  plume::warnings)

add_executable(plume_bench_render bench/bench_render.cpp)
# render/src's GL helpers for the upload-bandwidth row (--upload-mib).
target_include_directories(plume_bench_render PRIVATE ${PROJECT_SOURCE_DIR}/render/src)
target_link_libraries(plume_bench_render PRIVATE plume::render plume::cache plume::ingest plume::kernels plume::demo CLI11::CLI11
  plume::warnings)

# Sampling forms of a sparse step on this GL (issue 6): brick atlas vs dense texture vs NanoVDB
# (PNanoVDB.h in GLSL). A microbenchmark of the renderer's internals: it uses render/src's GL
# helpers directly. The NanoVDB conversion is a translation unit of its own (OpenVDB headers).
add_library(plume_bench_nanovdb STATIC bench/BenchNanoVdb.cpp)
target_link_libraries(plume_bench_nanovdb PRIVATE plume::kernels OpenVDB::openvdb plume::warnings)
target_link_libraries(plume_bench_nanovdb PUBLIC plume::cache)
find_file(PLUME_PNANOVDB_HEADER nanovdb/PNanoVDB.h REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(BENCH_EPOXY REQUIRED IMPORTED_TARGET epoxy)
add_executable(plume_bench_sampling bench/bench_sampling.cpp)
target_include_directories(plume_bench_sampling PRIVATE ${PROJECT_SOURCE_DIR}/render/src)
target_compile_definitions(plume_bench_sampling PRIVATE PLUME_PNANOVDB_HEADER="${PLUME_PNANOVDB_HEADER}")
target_link_libraries(plume_bench_sampling PRIVATE plume_bench_nanovdb plume::render plume::kernels plume::demo
  PkgConfig::BENCH_EPOXY CLI11::CLI11 plume::warnings)
target_link_libraries(plume_bench_render PRIVATE PkgConfig::BENCH_EPOXY)

# Ambient occlusion (issue 8): ours vs ray-traced sphere AO on a subset, accuracy sweep.
add_executable(plume_bench_ao bench/bench_ao.cpp)
target_link_libraries(plume_bench_ao PRIVATE plume::cache plume::kernels plume::demo TBB::tbb CLI11::CLI11 plume::warnings)

# Trajectory arrows (issue 7): pathline clustering, the paper's greedy loop vs the spatial hash.
add_executable(plume_bench_arrows bench/bench_arrows.cpp)
target_link_libraries(plume_bench_arrows PRIVATE plume::kernels plume::demo CLI11::CLI11 plume::warnings)

# Particles as spheres (issue 8): first render, re-render, step change from the cache, memory;
# tools/bench/bench_spheres.sh runs it beside ParaView's Point Gaussian.
add_executable(plume_bench_spheres bench/bench_spheres.cpp)
target_link_libraries(plume_bench_spheres PRIVATE plume::render plume::kernels plume::demo CLI11::CLI11
  plume::warnings)

add_executable(plume_bench_read bench/bench_read.cpp)
target_link_libraries(plume_bench_read PRIVATE plume::ingest hdf5::hdf5 CLI11::CLI11
  plume::warnings)

# Bake benchmark (issue 4): ours vs the paper's k-d tree gather and OpenVDB's rasterizers.
# OpenVDB's PointRasterizeFrustum.h needs C++17 (see TOOLCHAIN.md), so its peers are a small
# C++17 library of their own; nothing else in the driver includes OpenVDB.
add_library(plume_bench_bake_vdb STATIC bench/BakePeersVdb.cpp)
set_target_properties(plume_bench_bake_vdb PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
target_link_libraries(plume_bench_bake_vdb PRIVATE OpenVDB::openvdb
  TBB::tbb plume::warnings)

set(_bake_sources bench/bench_bake.cpp bench/FmaPeak.cpp)
if(TARGET nanoflann::nanoflann)
  list(APPEND _bake_sources bench/BakePeerKdTree.cpp)
endif()
add_executable(plume_bench_bake ${_bake_sources})
target_link_libraries(plume_bench_bake PRIVATE plume_bench_bake_vdb plume::kernels plume::demo
  plume::ingest TBB::tbb CLI11::CLI11 plume::warnings)
if(TARGET nanoflann::nanoflann)
  target_link_libraries(plume_bench_bake PRIVATE nanoflann::nanoflann)
  target_compile_definitions(plume_bench_bake PRIVATE PLUME_BENCH_HAS_NANOFLANN=1)
endif()
# The OpenCL row appears once the OpenCL backend's header is in the tree.
if(EXISTS "${PROJECT_SOURCE_DIR}/kernels/include/plume/kernels/KdeOpenCl.h")
  target_compile_definitions(plume_bench_bake PRIVATE PLUME_BENCH_HAS_OPENCL=1)
endif()

# The compact playback form vs the OpenVDB form (issue 15 item 2): bytes, load, upload, frame error.
add_executable(plume_bench_compact bench/bench_compact.cpp)
target_link_libraries(plume_bench_compact PRIVATE plume::render plume::cache plume::ingest CLI11::CLI11 plume::warnings)

# The viewer's GPU residency (issue 15 item 3, --gpu-memory): upload on that path vs the one-step path.
add_executable(plume_bench_gpumem bench/bench_gpumem.cpp)
target_link_libraries(plume_bench_gpumem PRIVATE plume::render plume::cache plume::ingest CLI11::CLI11 plume::warnings)

# The preview's quality table (issue 16): preview frames against the exact frame, and their time.
add_executable(plume_bench_preview bench/bench_preview.cpp)
target_link_libraries(plume_bench_preview PRIVATE plume::render plume::cache plume::ingest CLI11::CLI11 plume::warnings)
