# SPDX-License-Identifier: MIT
# plume_cache: the disk cache of baked steps (.vdb), the normalisation reference, and the
# memory-budgeted streaming StepCache. PlayOrder.cpp and StepCache.cpp include no OpenVDB, HDF5
# or TBB header: the thread-sanitizer test (plume_stepcache_tsan_tests) compiles them alone.
add_library(plume_cache STATIC
  src/Allocator.cpp
  src/Arrows.cpp
  src/AtomicFile.cpp
  src/BinaryEntry.cpp
  src/BrickEntry.cpp
  src/BrickVolume.cpp
  src/CheckedWrite.cpp
  src/DensityReference.cpp
  src/DiskCache.cpp
  src/OcclusionProduct.cpp
  src/ParticleSet.cpp
  src/PlayOrder.cpp
  src/Preview.cpp
  src/ProductRequest.cpp
  src/StepBaker.cpp
  src/StepBakerSource.cpp
  src/StepProducts.cpp
  src/StepCache.cpp
  src/TiledBake.cpp
  src/TileEntry.cpp
  src/VdbGrids.cpp
  src/Workspace.cpp)
add_library(plume::cache ALIAS plume_cache)
target_include_directories(plume_cache PUBLIC include)
# OpenVDB is public: cache/VdbGrids.h (the .vdb format, this module's) names its grid types.
target_link_libraries(plume_cache PUBLIC plume::ingest plume::kernels plume::core OpenVDB::openvdb
  PRIVATE nlohmann_json::nlohmann_json plume::warnings)
