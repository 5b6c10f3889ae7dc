#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Packs what tools/gpu-check.sh runs into one archive that travels with the working tree to a
# machine without Debian's packages or a network (docs/GPU.md): the stripped binaries, every
# shared library they load that is not the C library (glibc and libstdc++ ride in folders of
# their own, used only if that machine's are too old), and the golden file the render tests
# read. The checkout's tests/baselines travel with the tree itself.
# Usage: tools/gpu-bundle.sh [BUILD_DIR] [OUT]   (default build, .gpu/plume-gpu.tar.gz)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build=${1:-$here/build}
out=${2:-$here/.gpu/plume-gpu.tar.gz}
limit_mib=${PLUME_BUNDLE_LIMIT_MIB:-56}  # what travels is 64 MiB with the checkout (about 3 MiB)
bins=(tools/plume tools/plume_bench_bake tools/plume_bench_render tools/plume_bench_spheres
  tests/plume_render_tests)

stage=$(mktemp -d)
trap 'rm -rf "$stage"' EXIT
mkdir -p "$stage/bin" "$stage/lib" "$stage/lib-glibc" "$stage/lib-cxx" "$stage/data/golden"
for b in "${bins[@]}"; do
  [ -x "$build/$b" ] || { echo "gpu-bundle: $build/$b is not built (cmake --build $build)" >&2; exit 1; }
  strip --strip-unneeded -o "$stage/bin/$(basename "$b")" "$build/$b"
done
# Libraries: the union of what ldd resolves for the binaries.
ldd "${bins[@]/#/$build/}" | awk '$2 == "=>" && $3 ~ /^\// { print $3 } $1 ~ /^\/.*ld-linux/ { print $1 }' \
  | sort -u | while read -r lib; do
    name=$(basename "$lib")
    case "$name" in
      ld-linux*|libc.so*|libm.so*|libdl.so*|libpthread.so*|librt.so*|libresolv.so*) dest=lib-glibc ;;
      libstdc++.so*|libgcc_s.so*) dest=lib-cxx ;;
      *) dest=lib ;;
    esac
    cp -L "$lib" "$stage/$dest/$name"
    [ "$dest" = lib-glibc ] || strip --strip-unneeded "$stage/$dest/$name" 2>/dev/null || true
  done
# epoxy opens glvnd's libraries at run time (ldd does not list them); the lent machine may lack
# them. The vendor libraries (Mesa, NVIDIA) are not carried: NVIDIA's come from the machine.
for name in libEGL.so.1 libGLdispatch.so.0 libOpenGL.so.0 libGL.so.1 libGLX.so.0; do
  lib=$(ldconfig -p | awk -v n="$name" '$1 == n && /x86-64/ { print $NF; exit }')
  [ -n "$lib" ] || { echo "gpu-bundle: $name not found (Debian: libegl1 libopengl0 libgl1 libglx0)" >&2; exit 1; }
  cp -L "$lib" "$stage/lib/$name"
done
golden="${PLUME_TEST_DATA:-$here/tests/data}/golden/kde_eq1_eq2_eq3.json"
cp "$golden" "$stage/data/golden/"
{
  echo "built $(date -u +%FT%TZ) from $(git -C "$here" rev-parse --short HEAD 2>/dev/null || echo '?') on $(. /etc/os-release; echo "$PRETTY_NAME")"
  echo "glibc $(getconf GNU_LIBC_VERSION | cut -d' ' -f2)"
  for b in "$stage"/bin/*; do echo "$(basename "$b"): $(ldd "$b" | awk '$2 == "=>" { printf "%s ", $1 }')"; done
} >"$stage/MANIFEST"
mkdir -p "$(dirname "$out")"
tar -C "$stage" -czf "$out" .
size_mib=$(( $(stat -c %s "$out") / 1048576 ))
echo "gpu-bundle: $out, ${size_mib} MiB ($(ls "$stage/lib" | wc -l) libraries, $(du -sm "$stage" | cut -f1) MiB unpacked)"
if [ "$size_mib" -gt "$limit_mib" ]; then
  echo "gpu-bundle: over ${limit_mib} MiB: it will not travel with the tree" >&2
  exit 1
fi
