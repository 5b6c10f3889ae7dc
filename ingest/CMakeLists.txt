# SPDX-License-Identifier: MIT
# plume_ingest: HDF5 particle layouts → ParticleStep. The only module that includes hdf5.h.
add_library(plume_ingest STATIC
  src/Common.cpp
  src/Dataset.cpp
  src/StepProblems.cpp
  src/Extent.cpp
  src/H5.cpp
  src/BakePlan.cpp
  src/H5PartReader.cpp
  src/H5PartWriter.cpp
  src/H5mdElements.cpp
  src/H5mdReader.cpp
  src/OpenPmdReader.cpp
  src/OpenPmdScan.cpp
  src/PartTypeReader.cpp
  src/PlainReader.cpp
  src/Query.cpp
  src/ReaderSupport.cpp
  src/Series.cpp
  src/StepAssembler.cpp
  src/Util.cpp)
add_library(plume::ingest ALIAS plume_ingest)
target_include_directories(plume_ingest PUBLIC include PRIVATE src)
target_link_libraries(plume_ingest
  PUBLIC plume::kernels plume::core glm::glm
  PRIVATE hdf5::hdf5 plume::warnings)
# The per-particle conversion loop is the read path's only compute; let it vectorise.
set_source_files_properties(src/StepAssembler.cpp PROPERTIES COMPILE_OPTIONS "-O3;-fopenmp-simd")
