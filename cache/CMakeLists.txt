# SPDX-License-Identifier: MIT
# plume_cache: disk cache of baked steps and the memory-budgeted StepCache (to come).
add_library(plume_cache INTERFACE)
add_library(plume::cache ALIAS plume_cache)
target_link_libraries(plume_cache INTERFACE plume::ingest)
