# SPDX-License-Identifier: MIT
# plume_core: what every module shares and nothing computes — the root error type, the one hash,
# byte sizes, the process's memory, the version, and PLUME_CHECK / PLUME_DCHECK. Below kernels;
# depends on the standard library only.
add_library(plume_core STATIC
  src/Bytes.cpp
  src/Check.cpp
  src/ProcessMemory.cpp
  src/Version.cpp)
add_library(plume::core ALIAS plume_core)
target_include_directories(plume_core PUBLIC include)
target_compile_definitions(plume_core PRIVATE PLUME_VERSION_STRING="${PROJECT_VERSION}")
target_link_libraries(plume_core PRIVATE plume::warnings)
