# SPDX-License-Identifier: MIT
find_package(GTest REQUIRED)
include(GoogleTest)

# The test data is part of the repository (tests/data, README.md there says where each file
# comes from): a clone anywhere tests the same files. PLUME_TEST_DATA names another folder.
set(PLUME_TEST_DATA "${CMAKE_CURRENT_SOURCE_DIR}/data" CACHE PATH
  "Folder with the test data (real/, sim/, golden/); default: the checkout's tests/data")
if(NOT EXISTS "${PLUME_TEST_DATA}/README.md")
  message(FATAL_ERROR "PLUME_TEST_DATA=${PLUME_TEST_DATA} holds no test data (no README.md)")
endif()
add_compile_definitions(PLUME_TEST_DATA="${PLUME_TEST_DATA}")

# One executable per module; labels: unit (fast), cli (runs the plume binary), demo.
add_executable(plume_core_tests core/check_test.cpp core/check_dcheck_on_test.cpp
  core/check_dcheck_off_test.cpp core/bytes_test.cpp core/hash_test.cpp core/process_memory_test.cpp)
target_link_libraries(plume_core_tests PRIVATE plume::core GTest::gtest_main plume::warnings)
gtest_discover_tests(plume_core_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

add_executable(plume_ingest_tests
  ingest/TestFiles.cpp
  ingest/h5part_test.cpp
  ingest/h5md_test.cpp
  ingest/openpmd_test.cpp
  ingest/parttype_test.cpp
  ingest/plain_test.cpp
  ingest/bad_input_test.cpp
  ingest/reader_checks_test.cpp
  ingest/precision_test.cpp
  ingest/real_files_test.cpp
  ingest/read_identity_test.cpp
  ingest/read_paths_test.cpp
  ingest/util_test.cpp
  ingest/query_test.cpp
  ingest/extent_test.cpp
  ingest/sanitizer_options.cpp)
target_include_directories(plume_ingest_tests PRIVATE ingest ${PROJECT_SOURCE_DIR}/ingest/src)
target_link_libraries(plume_ingest_tests PRIVATE plume::ingest hdf5::hdf5 GTest::gtest_main
  plume::warnings)
gtest_discover_tests(plume_ingest_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

add_executable(plume_kernels_tests kernels/kde_reference_test.cpp kernels/kde_backends_test.cpp
  kernels/kde_binned_test.cpp
  kernels/kde_opencl_test.cpp kernels/occlusion_test.cpp
  kernels/cl_shared_test.cpp)
# kernels/src for the OpenCL program cache's private (CL-free) headers.
target_include_directories(plume_kernels_tests PRIVATE kernels ${PROJECT_SOURCE_DIR}/kernels/src)
target_link_libraries(plume_kernels_tests PRIVATE plume::kernels nlohmann_json::nlohmann_json
  GTest::gtest_main plume::warnings OpenCL::OpenCL)
# PoCL's kernel cache and Plume's program cache under the build folder: repeatable runs. (The
# second is set by the tests themselves: gtest_discover_tests passes one ENVIRONMENT entry
# intact, not a list.)
target_compile_definitions(plume_kernels_tests PRIVATE
  PLUME_TEST_CL_CACHE="${CMAKE_CURRENT_BINARY_DIR}/plume-cl-cache")
gtest_discover_tests(plume_kernels_tests PROPERTIES LABELS unit
  ENVIRONMENT "POCL_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/pocl-cache" DISCOVERY_TIMEOUT 60)

# Trajectory arrows (issue 7): pathline clustering, pathline assembly and the cached product.
add_executable(plume_arrows_tests kernels/pathlines_test.cpp cache/arrows_test.cpp)
target_link_libraries(plume_arrows_tests PRIVATE plume::cache GTest::gtest_main plume::warnings)
gtest_discover_tests(plume_arrows_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

add_executable(plume_cache_tests cache/bake_cache_test.cpp cache/density_reference_test.cpp
  cache/bake_plan_test.cpp cache/step_cache_test.cpp cache/step_stream_test.cpp cache/particle_product_test.cpp cache/occlusion_product_test.cpp cache/product_request_test.cpp cache/bricks_test.cpp cache/tiled_bake_test.cpp ingest/TestFiles.cpp
  ingest/sanitizer_options.cpp
  cache/cache_integrity_test.cpp cache/vdb_grids_test.cpp cache/preview_test.cpp
  cache/portable_cache_test.cpp)
# cache/src: the envelope and the write-fault hooks of the fault-injection tests.
target_include_directories(plume_cache_tests PRIVATE ingest cache ${PROJECT_SOURCE_DIR}/cache/src)
target_link_libraries(plume_cache_tests PRIVATE plume::cache hdf5::hdf5 GTest::gtest_main
  plume::warnings)
gtest_discover_tests(plume_cache_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# The streaming cache under the thread sanitizer, in every build: its own sources (which include
# no OpenVDB, HDF5 or TBB header) and its tests against the synthetic source only. TBB, PoCL,
# HDF5 and OpenVDB stay out: they are not instrumented and would give false reports.
option(PLUME_STEPCACHE_TSAN "Build and run the StepCache tests under -fsanitize=thread" ON)
if(PLUME_STEPCACHE_TSAN AND (NOT PLUME_SANITIZE OR PLUME_SANITIZE STREQUAL "thread"))
  add_executable(plume_stepcache_tsan_tests cache/step_cache_test.cpp
    ${PROJECT_SOURCE_DIR}/cache/src/StepCache.cpp ${PROJECT_SOURCE_DIR}/cache/src/PlayOrder.cpp
    ${PROJECT_SOURCE_DIR}/core/src/Bytes.cpp)
  target_include_directories(plume_stepcache_tsan_tests PRIVATE cache
    ${PROJECT_SOURCE_DIR}/cache/include ${PROJECT_SOURCE_DIR}/kernels/include
    ${PROJECT_SOURCE_DIR}/core/include)
  target_compile_options(plume_stepcache_tsan_tests PRIVATE -fsanitize=thread -fno-omit-frame-pointer -g)
  target_link_options(plume_stepcache_tsan_tests PRIVATE -fsanitize=thread)
  target_link_libraries(plume_stepcache_tsan_tests PRIVATE GTest::gtest_main plume::warnings)
  gtest_discover_tests(plume_stepcache_tsan_tests TEST_PREFIX "tsan." PROPERTIES LABELS tsan
    DISCOVERY_TIMEOUT 60 ENVIRONMENT "TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1")
endif()

add_executable(plume_render_tests render/render_test.cpp render/baseline_test.cpp render/particles_test.cpp render/arrows_render_test.cpp render/occlusion_render_test.cpp
  render/emphasis_shader_test.cpp render/volume_quality_test.cpp render/compact_render_test.cpp render/gpu_residency_test.cpp render/ray_bounds_test.cpp render/brick_parts_test.cpp render/viewer_draw_test.cpp render/products_test.cpp render/output_file_test.cpp render/framing_test.cpp
  render/viewer_panels_test.cpp render/gl_helpers_test.cpp render/sprite_size_test.cpp ingest/TestFiles.cpp)
target_link_libraries(plume_render_tests PRIVATE plume::render plume::kernels plume::demo plume::ingest hdf5::hdf5
  nlohmann_json::nlohmann_json GTest::gtest_main plume::warnings)
# emphasis_shader_test runs the raycaster's own GLSL and the viewer tests use ViewerArrows.h:
# render/src's internals; products_test writes files with the ingest tests' helpers.
target_include_directories(plume_render_tests PRIVATE ${PROJECT_SOURCE_DIR}/render/src ingest)
# viewer_panels_test drives the side bar through ImGui's own state (headless, no window).
find_package(PkgConfig REQUIRED)
pkg_check_modules(PLUME_TEST_IMGUI REQUIRED IMPORTED_TARGET imgui)
target_link_libraries(plume_render_tests PRIVATE PkgConfig::PLUME_TEST_IMGUI)
target_compile_definitions(plume_render_tests PRIVATE
  PLUME_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The reference images are made on llvmpipe: baseline_test.cpp pins it (gtest_discover_tests
# cannot pass more than one ENVIRONMENT entry).
gtest_discover_tests(plume_render_tests PROPERTIES LABELS render DISCOVERY_TIMEOUT 60)

# Every shader program the renderer links, each raycaster variant with its preamble, validated
# and linked by glslangValidator as GLSL 4.50 core (labels unit, shaders; no GL context needed).
find_program(PLUME_GLSLANG_VALIDATOR glslangValidator)
if(NOT PLUME_GLSLANG_VALIDATOR)
  message(WARNING "glslangValidator not found (Debian: glslang-tools): the shader validation tests will fail")
  set(PLUME_GLSLANG_VALIDATOR "")
endif()
add_executable(plume_shader_tests render/shader_validation_test.cpp)
target_include_directories(plume_shader_tests PRIVATE ${PROJECT_SOURCE_DIR}/render/src)
target_link_libraries(plume_shader_tests PRIVATE plume::render GTest::gtest_main plume::warnings)
target_compile_definitions(plume_shader_tests PRIVATE PLUME_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PLUME_GLSLANG_VALIDATOR="${PLUME_GLSLANG_VALIDATOR}" PLUME_TEST_OUTPUT="${CMAKE_CURRENT_BINARY_DIR}")
gtest_discover_tests(plume_shader_tests TEST_PREFIX "shaders." PROPERTIES LABELS "unit;shaders" DISCOVERY_TIMEOUT 60)

if(TARGET plume_demo)
  add_executable(plume_demo_tests
    demo/karman_test.cpp
    demo/jet_test.cpp
    demo/dambreak_test.cpp
    demo/synthetic_test.cpp)
  target_link_libraries(plume_demo_tests PRIVATE plume::demo plume::ingest hdf5::hdf5 GTest::gtest_main plume::warnings)
  gtest_discover_tests(plume_demo_tests PROPERTIES LABELS demo DISCOVERY_TIMEOUT 60)
endif()

add_executable(plume_cli_tests cli/cli_test.cpp cli/bake_cli_test.cpp cli/render_cli_test.cpp cli/arrows_cli_test.cpp
  cli/play_cli_test.cpp cli/particles_cli_test.cpp cli/query_cli_test.cpp cli/movie_cli_test.cpp cli/outputs_cli_test.cpp
  cli/reader_checks_cli_test.cpp cli/exit_codes_test.cpp ingest/TestFiles.cpp
  cli/cache_cli_test.cpp cli/preview_cli_test.cpp cli/view_gpu_cli_test.cpp)
target_include_directories(plume_cli_tests PRIVATE ingest)
target_link_libraries(plume_cli_tests PRIVATE plume::ingest plume::render hdf5::hdf5 nlohmann_json::nlohmann_json
  GTest::gtest_main plume::warnings)
target_compile_definitions(plume_cli_tests PRIVATE
  PLUME_BINARY="$<TARGET_FILE:plume>")
add_dependencies(plume_cli_tests plume)
gtest_discover_tests(plume_cli_tests PROPERTIES LABELS cli DISCOVERY_TIMEOUT 60)

# Smoke run of the bake benchmark (label bench): small sizes so the driver cannot rot; it
# fails only on a crash or on our backends missing the float64 reference, never on timings.
if(TARGET plume_bench_bake)
  add_test(NAME bench_bake_quick COMMAND plume_bench_bake --quick
    --dir ${CMAKE_CURRENT_BINARY_DIR}/bench-bake-quick)
  set_tests_properties(bench_bake_quick PROPERTIES LABELS bench TIMEOUT 120
    ENVIRONMENT "POCL_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/pocl-cache")
endif()
if(TARGET plume_bench_ao)
  add_test(NAME bench_ao_quick COMMAND plume_bench_ao --quick)
  set_tests_properties(bench_ao_quick PROPERTIES LABELS bench TIMEOUT 120)
endif()

# Smoke runs of the read benchmark (label bench): every layout, both peers, --keep-open and
# --profile; fail when a read gives other counts or ids than were written.
if(TARGET plume_bench_read)
  add_test(NAME bench_read_quick COMMAND plume_bench_read --particles 70000 --repeats 1)
  add_test(NAME bench_read_quick_kept
           COMMAND plume_bench_read --particles 70000 --repeats 1 --keep-open)
  add_test(NAME bench_read_quick_profile
           COMMAND plume_bench_read --particles 70000 --repeats 2 --profile openPMD)
  set_tests_properties(bench_read_quick bench_read_quick_kept bench_read_quick_profile
                       PROPERTIES LABELS bench TIMEOUT 120)
endif()

# Smoke run of the arrows benchmark (label bench): tiny sizes, fails only when the clusters differ.
if(TARGET plume_bench_arrows)
  add_test(NAME bench_arrows_quick COMMAND plume_bench_arrows --sizes 3000 --steps 3 --repeats 1)
  set_tests_properties(bench_arrows_quick PROPERTIES LABELS bench TIMEOUT 120)
endif()

# tools/gpu-check.sh --quick (issue 21, label gpu-check): the first-GPU-run script at small sizes
# on this machine's llvmpipe and PoCL (it says so in its report), so the script cannot rot. It
# fails when a step fails; timings are printed, never judged.
if(TARGET plume_bench_render AND TARGET plume_bench_bake AND TARGET plume_bench_spheres)
  add_test(NAME gpu_check_quick COMMAND bash ${PROJECT_SOURCE_DIR}/tools/gpu-check.sh --quick
    --build ${PROJECT_BINARY_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/gpu-check-quick)
  set_tests_properties(gpu_check_quick PROPERTIES LABELS gpu-check TIMEOUT 120 RUN_SERIAL TRUE)
endif()

# The cluster bake under mpirun -n 2 (issue 17, label mpi): plume bake's MPI path end to end.
if(PLUME_MPI)
  add_executable(plume_mpi_tests cli/mpi_bake_cli_test.cpp ingest/TestFiles.cpp)
  target_include_directories(plume_mpi_tests PRIVATE ingest)
  target_link_libraries(plume_mpi_tests PRIVATE plume::ingest plume::render hdf5::hdf5 GTest::gtest_main
    plume::warnings)
  target_compile_definitions(plume_mpi_tests PRIVATE PLUME_BINARY="$<TARGET_FILE:plume>"
    PLUME_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(plume_mpi_tests plume)
  gtest_discover_tests(plume_mpi_tests PROPERTIES LABELS "mpi;cli" DISCOVERY_TIMEOUT 60)
endif()

# The build without MPI (-DPLUME_MPI=OFF) stays working (label nompi): tools/check-no-mpi.sh
# configures a sibling build folder with the same flags, so ccache serves every object and only
# plume is linked (about a minute here), then checks that it bakes and that under a launcher it
# says how to get the MPI build. A test rather than a separate CI job: the README's one test
# command (and so .ci/run) covers it.
add_test(NAME build_without_mpi COMMAND bash ${PROJECT_SOURCE_DIR}/tools/check-no-mpi.sh
  --build ${PROJECT_BINARY_DIR} --build-type ${CMAKE_BUILD_TYPE} --
  -DPLUME_SANITIZE=${PLUME_SANITIZE} -DPLUME_WERROR=${PLUME_WERROR})
set_tests_properties(build_without_mpi PROPERTIES LABELS nompi TIMEOUT 1200 RUN_SERIAL TRUE)

# House style (label style, issue 18 item 5): every C++ file of the repository as .clang-format
# says (clang-format 14, installed by tools/setup.sh); `tools/check-format.sh --fix` rewrites them.
add_test(NAME check_format COMMAND bash ${PROJECT_SOURCE_DIR}/tools/check-format.sh)
set_tests_properties(check_format PROPERTIES LABELS style TIMEOUT 300)
