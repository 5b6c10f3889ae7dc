# SPDX-License-Identifier: MIT
# plume_demo: the built-in demo sequences (generators + H5Part output).
add_library(plume_demo STATIC
  src/Demo.cpp
  src/Karman.cpp
  src/Jet.cpp
  src/DamBreak.cpp
  src/Synthetic.cpp
  src/SphCache.cpp
  src/SphField.cpp
  src/SphSolver.cpp)
add_library(plume::demo ALIAS plume_demo)
target_include_directories(plume_demo PUBLIC include PRIVATE src)
target_link_libraries(plume_demo PUBLIC plume::ingest PRIVATE plume::warnings TBB::tbb)
