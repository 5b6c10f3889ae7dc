#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Installs every Debian 12 package Plume needs, then configures and builds in build/.
# Idempotent; run as root (or with sudo available). Peers such as ParaView are not installed here.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_type="${PLUME_BUILD_TYPE:-RelWithDebInfo}"

packages=(
  build-essential cmake ninja-build ccache pkg-config git
  libhdf5-dev hdf5-tools
  libopenvdb-dev libnanovdb-dev libblosc-dev libtbb-dev libboost-iostreams-dev
  libopenvdb-tools  # vdb_print: the tests check that cache entries stay plain OpenVDB files
  pocl-opencl-icd ocl-icd-opencl-dev opencl-headers opencl-clhpp-headers clinfo
  libglfw3-dev libglm-dev libimgui-dev libegl-dev libgl-dev libepoxy-dev
  xvfb xauth mesa-utils libegl-mesa0 libgl1-mesa-dri
  libgtest-dev libgmock-dev libbenchmark-dev nlohmann-json3-dev libcli11-dev
  libpng-dev libstb-dev glslang-tools libnanoflann-dev clang-format
  ffmpeg  # plume render --movie runs the ffmpeg program
  openmpi-bin libopenmpi-dev  # mpirun plume bake: the cluster bake (docs/CLUSTER.md)
)

as_root() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "plume setup: installing ${#missing[@]} packages: ${missing[*]}"
  as_root apt-get update -q
  DEBIAN_FRONTEND=noninteractive as_root apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "plume setup: all ${#packages[@]} packages already installed"
fi

export CCACHE_DIR="${CCACHE_DIR:-$HOME/.ccache}"
# Paths relative to the checkout, and no working directory in the hash: a fresh clone elsewhere
# (CI) or a second build folder reuses what an earlier build compiled.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$here}" CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-true}"
cmake -S "$here" -B "$here/build" -G Ninja -DCMAKE_BUILD_TYPE="$build_type" ${PLUME_CMAKE_ARGS:-}
cmake --build "$here/build"
echo "plume setup: built $here/build/tools/plume"
