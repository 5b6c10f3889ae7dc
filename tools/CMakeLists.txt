# SPDX-License-Identifier: MIT
add_subdirectory(demo)

add_executable(plume
  plume/main.cpp
  plume/InfoCommand.cpp
  plume/DemoCommand.cpp
  plume/BakeCommand.cpp
  plume/BakeFlags.cpp
  plume/RenderCommand.cpp
  plume/StepRange.cpp)
target_include_directories(plume PRIVATE plume)
target_link_libraries(plume PRIVATE plume::render plume::cache plume::demo plume::ingest CLI11::CLI11
  nlohmann_json::nlohmann_json plume::warnings)

add_executable(plume_accuracy_bake bench/accuracy_bake.cpp)
target_link_libraries(plume_accuracy_bake PRIVATE plume::kernels plume::demo glm::glm CLI11::CLI11
  plume::warnings)

add_executable(plume_bench_render bench/bench_render.cpp)
target_link_libraries(plume_bench_render PRIVATE plume::render plume::kernels plume::demo CLI11::CLI11
  plume::warnings)

add_executable(plume_bench_read bench/bench_read.cpp)
target_link_libraries(plume_bench_read PRIVATE plume::ingest hdf5::hdf5 CLI11::CLI11
  plume::warnings)
