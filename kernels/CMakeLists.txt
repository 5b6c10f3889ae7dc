# SPDX-License-Identifier: MIT
# plume_kernels: compute on arrays and grids (KDE backends, AO, pathline clustering). No file
# formats: the .vdb files are cache's (cache/VdbGrids.h), so kernels needs no OpenVDB.
add_library(plume_kernels STATIC
  src/Bake.cpp
  src/ClRuntime.cpp
  src/ClSupport.cpp
  src/GridEstimate.cpp
  src/KdeBinned.cpp
  src/KdeBins.cpp
  src/KdeBlockKernelAvx2.cpp
  src/KdeBlockKernelAvx512.cpp
  src/KdeBlockKernelSse2.cpp
  src/KdeOpenCl.cpp
  src/OpenClBins.cpp
  src/Pathlines.cpp
  src/ProgramCache.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/KdeOpenClSource.cpp
  src/KdeReference.cpp
  src/Occlusion.cpp)
add_library(plume::kernels ALIAS plume_kernels)
target_include_directories(plume_kernels PUBLIC include)
target_link_libraries(plume_kernels PUBLIC plume::core PRIVATE plume::warnings TBB::tbb)
# The CPU bake's block kernel, once per instruction set (KdeBinned.cpp picks one at run time;
# the rest of the library stays generic x86-64). -fno-trapping-math lets GCC if-convert and
# vectorise the branch-free placement loops.
set_source_files_properties(src/KdeBlockKernelSse2.cpp PROPERTIES COMPILE_OPTIONS "-O3;-fno-trapping-math")
set_source_files_properties(src/KdeBlockKernelAvx2.cpp PROPERTIES COMPILE_OPTIONS "-O3;-fno-trapping-math;-mavx2;-mfma")
set_source_files_properties(src/KdeBlockKernelAvx512.cpp PROPERTIES COMPILE_OPTIONS
  "-O3;-fno-trapping-math;-mavx512f;-mavx512vl;-mavx512bw;-mavx512dq;-mavx2;-mfma;-mbmi2;-mpopcnt")

# kde.cl and the header it shares with the host (src/ClShared.h, put ahead of it when the
# program is built) are compiled into the library as strings: the binary never needs the source tree.
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/KdeOpenClSource.cpp
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/KdeOpenClSource.cpp
    -DNAMESPACE=plume::kernels::detail
    "-DINPUTS=${CMAKE_CURRENT_SOURCE_DIR}/src/ClShared.h|${CMAKE_CURRENT_SOURCE_DIR}/kde.cl"
    "-DSYMBOLS=kClSharedSource|kKdeClSource"
    -P ${PROJECT_SOURCE_DIR}/cmake/PlumeEmbedText.cmake
  DEPENDS kde.cl src/ClShared.h ${PROJECT_SOURCE_DIR}/cmake/PlumeEmbedText.cmake
  COMMENT "Embedding kernels/src/ClShared.h and kernels/kde.cl" VERBATIM)
target_link_libraries(plume_kernels PRIVATE OpenCL::OpenCL)
