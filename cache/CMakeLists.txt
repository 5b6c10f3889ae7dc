# SPDX-License-Identifier: MIT
# plume_cache: the disk cache of baked steps (.vdb), the normalisation reference, and (to come)
# the memory-budgeted StepCache.
add_library(plume_cache STATIC
  src/AtomicFile.cpp
  src/DensityReference.cpp
  src/DiskCache.cpp
  src/StepBaker.cpp)
add_library(plume::cache ALIAS plume_cache)
target_include_directories(plume_cache PUBLIC include)
target_link_libraries(plume_cache PUBLIC plume::ingest plume::kernels
  PRIVATE nlohmann_json::nlohmann_json plume::warnings)
