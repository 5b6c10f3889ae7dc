#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The build without MPI stays working (issue 17): configures a second build folder with
# -DPLUME_MPI=OFF beside BUILD (same depth, same flags, so ccache serves every object the main
# build compiled and only the plume target is built and linked), then checks what that plume
# does: a plain bake works, and under a launcher of 2 processes it refuses, saying how to get
# the MPI build. Usage: tools/check-no-mpi.sh --build BUILD [--build-type T] [-- CMAKE_ARGS...]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="" type="RelWithDebInfo"
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --build-type) type="$2"; shift 2 ;;
    --) shift; break ;;
    *) echo "check-no-mpi: unknown argument $1" >&2; exit 2 ;;
  esac
done
[ -n "$build" ] || { echo "check-no-mpi: --build BUILD is required" >&2; exit 2; }
out="${build%/}-nompi"
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$here}" CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-true}"
log="$out/check-no-mpi.log"
mkdir -p "$out"
start=$(date +%s)
cmake -S "$here" -B "$out" -G Ninja -DCMAKE_BUILD_TYPE="$type" -DPLUME_MPI=OFF -DPLUME_BUILD_TESTS=OFF "$@" >"$log" 2>&1 ||
  { cat "$log"; echo "check-no-mpi: configure with -DPLUME_MPI=OFF failed" >&2; exit 1; }
grep -q "plume: MPI bake OFF" "$log" || { echo "check-no-mpi: the configure did not turn MPI off" >&2; exit 1; }
cmake --build "$out" --target plume -- -j2 >>"$log" 2>&1 ||
  { tail -50 "$log"; echo "check-no-mpi: building plume with -DPLUME_MPI=OFF failed" >&2; exit 1; }
echo "check-no-mpi: configured and built $out/tools/plume in $(( $(date +%s) - start )) s"
if ldd "$out/tools/plume" | grep -q libmpi; then echo "check-no-mpi: plume links MPI" >&2; exit 1; fi

work="$out/check"
rm -rf "$work" && mkdir -p "$work"
"$out/tools/plume" demo karman --particles 500 --steps 2 --quiet --out "$work" >/dev/null
"$out/tools/plume" bake "$work/karman.h5part" --backend tbb --quiet --cache "$work/cache" >"$work/plain.out" 2>&1 ||
  { cat "$work/plain.out"; echo "check-no-mpi: a plain bake failed" >&2; exit 1; }
grep -q "baked 2 steps" "$work/plain.out" || { cat "$work/plain.out"; exit 1; }
set +e
OMPI_COMM_WORLD_SIZE=2 "$out/tools/plume" bake "$work/karman.h5part" --quiet --cache "$work/cache" >"$work/mpi.out" 2>&1
rc=$?
set -e
if [ "$rc" -ne 2 ] || ! grep -q "built without MPI" "$work/mpi.out" || ! grep -q -- "-DPLUME_MPI=ON" "$work/mpi.out"; then
  cat "$work/mpi.out"; echo "check-no-mpi: under a launcher of 2 it should refuse (exit 2, got $rc) and say how to get MPI" >&2; exit 1
fi
echo "check-no-mpi: ok (a plain bake works; under a launcher it says: $(head -c 160 "$work/mpi.out")...)"
