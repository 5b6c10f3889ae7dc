# SPDX-License-Identifier: MIT
# plume_kernels: compute on arrays and grids (KDE backends, later AO and pathline clustering).
add_library(plume_kernels STATIC
  src/Bake.cpp
  src/KdeBinned.cpp
  src/KdeReference.cpp
  src/VdbGrids.cpp
  src/Version.cpp)
add_library(plume::kernels ALIAS plume_kernels)
target_include_directories(plume_kernels PUBLIC include)
target_compile_definitions(plume_kernels PRIVATE PLUME_VERSION_STRING="${PROJECT_VERSION}")
target_link_libraries(plume_kernels PUBLIC OpenVDB::openvdb PRIVATE plume::warnings TBB::tbb)
