#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The first run on a GPU machine, in one script and one report (issue 21, docs/GPU.md):
#   1. devices: EGL must have chosen the NVIDIA GPU (not llvmpipe), OpenCL a GPU device;
#   2. the render tests with their reference images (tests/baselines, made on llvmpipe);
#   3. the OpenCL bake against the TBB bake on the host, 1M and 1e7 particles (plume_bench_bake);
#   4. raycaster frame times at 512x512 and 1920x1080, and the upload bandwidth (plume_bench_render);
#   5. sphere frame times at 1M and 1e7 particles (plume_bench_spheres);
#   6. `plume play --headless` at 1e7 particles per step.
# Without an NVIDIA GPU (no working nvidia-smi) it falls back to llvmpipe and PoCL's CPU device
# and says so in the report: those are not GPU figures. Every number in the report is printed
# by the run itself. A failed step is marked FAILED in the report and makes the exit status 1;
# on a GPU machine so does EGL or OpenCL landing on a CPU device.
#
# Usage: tools/gpu-check.sh [--quick] [--build DIR | --bundle TAR] [--report FILE] [--work DIR]
#   --quick    small sizes (the ctest test gpu_check_quick, well under 2 minutes on 2 cores)
#   --build    a build folder (default build/, when its binaries run here)
#   --bundle   an archive made by tools/gpu-bundle.sh (default .gpu/plume-gpu.tar.gz when the
#              build folder is absent or its binaries do not run here)
#   --report   the report file (default WORK/gpu-check-report.txt)
#   --work     scratch folder for inputs, caches and the unpacked bundle (default /tmp/plume-gpu-check)
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
quick=0 build="" bundle="" report="" work=/tmp/plume-gpu-check
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) quick=1 ;;
    --build) build=$2; shift ;;
    --bundle) bundle=$2; shift ;;
    --report) report=$2; shift ;;
    --work) work=$2; shift ;;
    -h|--help) sed -n '3,22p' "$0"; exit 0 ;;
    *) echo "gpu-check: unknown argument $1" >&2; exit 2 ;;
  esac
  shift
done
mkdir -p "$work"
work=$(cd "$work" && pwd)
report=${report:-$work/gpu-check-report.txt}
: >"$report" || { echo "gpu-check: cannot write $report" >&2; exit 2; }
start=$(date +%s)
failed=()
summary=()

say() { echo "$*" | tee -a "$report"; }
# Runs a step: NAME TIMEOUT_S SHELL-CODE (in a bash with the exported functions and variables
# below, pipefail on); its output goes to the report under a heading.
step() {
  local name=$1 limit=$2 code=$3
  say ""
  say "## $name   ($(date -u +%T), load $(cut -d' ' -f1 /proc/loadavg))"
  local t0=$(date +%s)
  local left=$(( deadline - t0 ))
  if [ $left -lt 5 ]; then
    say "-- $name: FAILED: not run, the script's ${budget} s are spent"
    failed+=("$name")
    return 1
  fi
  [ "$limit" -gt "$left" ] && limit=$left
  timeout --kill-after=10 "$limit" bash -c "set -o pipefail; $code" >>"$report" 2>&1
  local rc=$? t=$(( $(date +%s) - t0 ))
  if [ $rc -eq 0 ]; then
    say "-- $name: ok in ${t} s"
  else
    [ $rc -eq 124 ] && say "-- $name: FAILED: over its ${limit} s limit" || say "-- $name: FAILED (exit $rc) after ${t} s"
    failed+=("$name")
  fi
  return $rc
}

# --- the binaries: a build folder, else the bundle -------------------------------------------
libpath="" loader=""
run() {  # runs a Plume binary with the library path the bundle needs
  local exe=$1; shift
  if [ -n "$loader" ]; then "$loader" --library-path "$libpath" "$exe" "$@"
  elif [ -n "$libpath" ]; then LD_LIBRARY_PATH="$libpath${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" "$exe" "$@"
  else "$exe" "$@"; fi
}
from_build() {
  local b=$1
  bin_plume=$b/tools/plume bin_bake=$b/tools/plume_bench_bake bin_render=$b/tools/plume_bench_render
  bin_spheres=$b/tools/plume_bench_spheres bin_tests=$b/tests/plume_render_tests
  test_data=${PLUME_TEST_DATA:-$here/tests/data}
  "$bin_plume" --help >/dev/null 2>&1
}
from_bundle() {
  local tar=$1 dir=$work/bundle
  rm -rf "$dir" && mkdir -p "$dir" && tar -C "$dir" -xzf "$tar" || return 1
  bin_plume=$dir/bin/plume bin_bake=$dir/bin/plume_bench_bake bin_render=$dir/bin/plume_bench_render
  bin_spheres=$dir/bin/plume_bench_spheres bin_tests=$dir/bin/plume_render_tests test_data=$dir/data
  local nv=""
  for d in /usr/local/nvidia/lib64 /usr/local/nvidia/lib /usr/lib/x86_64-linux-gnu; do [ -d "$d" ] && nv="$nv:$d"; done
  # This machine's C and C++ libraries first; the carried ones only if those are too old.
  for try in "lib" "lib:lib-cxx" "glibc"; do
    case $try in
      glibc) libpath="$dir/lib-glibc:$dir/lib-cxx:$dir/lib$nv" loader=$(ls "$dir"/lib-glibc/ld-linux* 2>/dev/null | head -1) ;;
      *) libpath=$(echo "$try" | sed "s|\([^:]*\)|$dir/\1|g")$nv loader="" ;;
    esac
    if run "$bin_plume" --help >/dev/null 2>"$work/bundle-probe.err"; then
      bundle_mode=$try
      return 0
    fi
  done
  cat "$work/bundle-probe.err" >&2
  return 1
}
bundle_mode=""
if [ -n "$bundle" ]; then
  from_bundle "$bundle" || { say "gpu-check: FAILED: the bundle $bundle does not run here"; exit 1; }
  source_desc="bundle $bundle (libraries: $bundle_mode)"
elif from_build "${build:-$here/build}"; then
  source_desc="build folder ${build:-$here/build}"
elif [ -f "$here/.gpu/plume-gpu.tar.gz" ] && from_bundle "$here/.gpu/plume-gpu.tar.gz"; then
  source_desc="bundle $here/.gpu/plume-gpu.tar.gz (libraries: $bundle_mode)"
else
  say "gpu-check: FAILED: no runnable build in ${build:-$here/build} and no bundle (tools/gpu-bundle.sh makes one)"
  exit 1
fi

# --- the devices -------------------------------------------------------------------------------
gpu=0
if command -v nvidia-smi >/dev/null 2>&1 && nvidia-smi -L >/dev/null 2>&1; then gpu=1; fi
if [ $gpu -eq 1 ]; then
  # glvnd: only NVIDIA's EGL vendor, so that a Mesa on the machine cannot take the context.
  if [ -z "${__EGL_VENDOR_LIBRARY_FILENAMES:-}" ]; then
    for j in /usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json /usr/share/glvnd/egl_vendor.d/10_nvidia.json \
             /etc/glvnd/egl_vendor.d/10_nvidia.json; do
      [ -f "$j" ] && export __EGL_VENDOR_LIBRARY_FILENAMES=$j && break
    done
  fi
  # OpenCL: the ICD loader reads /etc/OpenCL/vendors; a container often has NVIDIA's library
  # without that file, so point the loader at it.
  if [ -z "${OCL_ICD_VENDORS:-}" ] && [ ! -f /etc/OpenCL/vendors/nvidia.icd ]; then
    nvcl=$(ldconfig -p 2>/dev/null | awk '/libnvidia-opencl.so.1/ { print $NF; exit }')
    [ -z "$nvcl" ] && nvcl=$(ls /usr/local/nvidia/lib64/libnvidia-opencl.so.1 2>/dev/null)
    if [ -n "$nvcl" ]; then
      mkdir -p "$work/icd" && echo "$nvcl" >"$work/icd/nvidia.icd" && export OCL_ICD_VENDORS=$work/icd
    fi
  fi
else
  export EGL_PLATFORM=surfaceless
fi
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$work/pocl-cache} PLUME_CL_CACHE=${PLUME_CL_CACHE:-$work/cl-cache}

say "# Plume gpu-check$([ $quick -eq 1 ] && echo ' --quick')"
say "date $(date -u +%FT%TZ); host $(hostname); $(nproc) cores; $(. /etc/os-release 2>/dev/null; echo "${PRETTY_NAME:-?}"); glibc $(getconf GNU_LIBC_VERSION 2>/dev/null | cut -d' ' -f2)"
say "commit $(git -C "$here" rev-parse --short HEAD 2>/dev/null || echo '?'); binaries from the $source_desc"
if [ $gpu -eq 1 ]; then
  say "GPU: $(nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader | head -1)"
  say "EGL vendor file: ${__EGL_VENDOR_LIBRARY_FILENAMES:-(glvnd default)}; OpenCL vendors: ${OCL_ICD_VENDORS:-/etc/OpenCL/vendors}"
else
  say "FALLBACK: no NVIDIA GPU here (nvidia-smi absent or failing): GL is Mesa's llvmpipe and OpenCL PoCL's"
  say "CPU device. These numbers are CPU figures, not GPU figures."
fi

# Each step has a limit; all of them end by the deadline (8 minutes on a GPU machine).
if [ $quick -eq 1 ]; then
  budget=110
  bake_sizes=(20000) bake_repeats=1 render_demo=karman render_steps=2 render_sizes=64,96x54 upload_mib=16
  sphere_sizes=(20000) play_particles=20000 sphere_size=192x108 repeats=2
  test_filter='Baselines.*'
  t_dev=30 t_tests=60 t_bake_20000=60 t_render=60 t_input_20000=60 t_spheres_20000=60 t_play=60
else
  budget=480
  bake_sizes=(1000000 10000000) bake_repeats=3 render_demo=jet render_steps=20 render_sizes=512,1920x1080 upload_mib=256
  sphere_sizes=(1000000 10000000) play_particles=10000000 sphere_size=1920x1080 repeats=5
  test_filter='*'
  # The limits add up to 470 s; the deadline cuts whatever runs late.
  t_dev=20 t_tests=70 t_bake_1000000=40 t_bake_10000000=90 t_render=50 t_input_1000000=20 t_input_10000000=60
  t_spheres_1000000=25 t_spheres_10000000=50 t_play=45
fi

deadline=$(( start + budget ))

# 1. Which devices EGL and OpenCL chose.
devices() {
  run "$bin_render" --devices | tee "$work/devices.txt" || return 1
  local gl cl
  gl=$(sed -n 's/^device: //p' "$work/devices.txt") cl=$(sed -n 's/^opencl: //p' "$work/devices.txt")
  if [ $gpu -eq 1 ]; then
    local bad=0
    case "$gl" in *NVIDIA*) echo "EGL: the NVIDIA device ($gl)" ;; *) echo "EGL: NOT the NVIDIA device: $gl"; bad=1 ;; esac
    case "$cl" in *", gpu") echo "OpenCL: a GPU device ($cl)" ;; *) echo "OpenCL: NOT a GPU device: $cl"; bad=1 ;; esac
    return $bad
  fi
  case "$gl" in *llvmpipe*) echo "EGL: llvmpipe (the fallback)" ;; *) echo "EGL: $gl" ;; esac
  case "$cl" in none*) echo "OpenCL: none ($cl): the OpenCL rows will fail"; return 1 ;; *) echo "OpenCL: $cl (the fallback)" ;; esac
}
# 2. The render tests with their reference images (the baselines of this checkout).
render_tests() {
  PLUME_SOURCE_DIR=$here PLUME_TEST_DATA=$test_data run "$bin_tests" --gtest_filter="$test_filter" \
    --gtest_brief=1 | tee "$work/render-tests.txt"
}
export -f run devices render_tests
export libpath loader gpu work here test_data test_filter bin_plume bin_bake bin_render bin_spheres bin_tests
step "devices" $t_dev devices
summary+=("devices: GL $(sed -n 's/^device: //p' "$work/devices.txt" 2>/dev/null); OpenCL $(sed -n 's/^opencl: //p' "$work/devices.txt" 2>/dev/null)")

step "render tests (gtest filter $test_filter)" $t_tests render_tests
summary+=("render tests: $(grep -E '^\[  (PASSED|FAILED)  \]' "$work/render-tests.txt" 2>/dev/null | tr '\n' ' ')")

# 3. The bake: OpenCL on the device against TBB on the host (uniform random particles).
for n in "${bake_sizes[@]}"; do
  limit=t_bake_$n
  step "bake, $n particles: OpenCL vs TBB" ${!limit} "
    run '$bin_bake' --particles $n --repeats $bake_repeats --skip-peers --skip-scaling --backends tbb,opencl \
      --inputs uniform --divisors 4 --check-blocks 2 --dir '$work/bake' | tee '$work/bake-$n.txt' &&
    grep -q 'ours OpenCL density' '$work/bake-$n.txt' && grep -q 'ours TBB density' '$work/bake-$n.txt' ||
    { echo 'no OpenCL or no TBB rows in the bake output'; exit 1; }"
  while read -r line; do summary+=("bake $n: $line"); done < <(awk '/ours (TBB|OpenCL)/ && !/Gpairs/ { printf "%-26s %s s, %s Mpart/s\n", $3" "$4" "$5, $7, $10 }' "$work/bake-$n.txt" 2>/dev/null)
done

# 4. Raycaster frame times and upload bandwidth.
step "raycaster ($render_demo, sizes $render_sizes) and upload" $t_render "
  run '$bin_render' --demos $render_demo --steps $render_steps --sizes $render_sizes --effects none,phong,silhouettes \
    --no-ray-step --repeats $repeats --upload-mib $upload_mib | tee '$work/render.txt'"
while read -r line; do summary+=("$line"); done < <(awk '/^upload:/ { print } $1 ~ /^(none|phong|silhouettes)$/ { printf "raycaster %-11s %9s: %s ms (empty-space skipping on)\n", $1, $2, $3 }' "$work/render.txt" 2>/dev/null)

# 5. Spheres; 6. play. One demo file per size (jet: the multi-threaded demo writer).
for n in "${sphere_sizes[@]}"; do
  dir=$work/input-$n
  if [ ! -f "$dir/jet.h5part" ]; then
    rm -rf "$dir"
    limit=t_input_$n
    step "write the jet demo, $n particles x 3 steps" ${!limit} "run '$bin_plume' demo jet --particles $n --steps 3 --quiet --out '$dir'" || continue
  fi
  limit=t_spheres_$n
  step "spheres, $n particles at $sphere_size" ${!limit} "
    run '$bin_spheres' '$dir/jet.h5part' --steps 2 --size $sphere_size --repeats $repeats | tee '$work/spheres-$n.txt'"
  while read -r line; do summary+=("spheres $n: $line"); done < <(grep -E '^  (re-render|step change)' "$work/spheres-$n.txt" 2>/dev/null | sed 's/^ *//')
done
dir=$work/input-$play_particles
if [ -f "$dir/jet.h5part" ]; then
  rm -rf "$work/play-cache"
  step "plume play --headless, $play_particles particles per step" $t_play "
    run '$bin_plume' play '$dir/jet.h5part' --headless --fps 1000 --stats --memory 16GiB --cache '$work/play-cache' | tee '$work/play.txt'"
  while read -r line; do summary+=("play $play_particles: $line"); done < <(grep -E '^(played|  work|  latency)' "$work/play.txt" 2>/dev/null | sed 's/^ *//')
else
  say "-- plume play: FAILED: no input file (the demo step above failed)"
  failed+=("play")
fi

say ""
say "## summary ($(( $(date +%s) - start )) s in all)"
[ $gpu -eq 1 ] || say "FALLBACK: llvmpipe and PoCL's CPU device, not a GPU"
for l in "${summary[@]}"; do say "  $l"; done
if [ ${#failed[@]} -gt 0 ]; then
  say "FAILED steps: $(printf '%s; ' "${failed[@]}")"
  say "report: $report"
  exit 1
fi
say "all steps ok; report: $report"
