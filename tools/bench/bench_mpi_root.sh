#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Does rank 0's own baking slow the cluster bake? mpirun -n 2 (rank 0 bakes and serves the
# queue from a thread) against PLUME_MPI_ROOT_SERVES_ONLY=1 with -n 3 (the same two bakers,
# rank 0 only serving) and with -n 2 (one baker), alternated, 3 repeats. Needs the 1e6-particle
# file of bench_mpi_bake.sh --particles 1000000 --steps 16 (or FILE as $1); PLUME as $2.
set -euo pipefail
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
F="${1:-${TMPDIR:-/tmp}/plume-bench-mpi/data-synthetic-1000000-16/synthetic.h5part}"
P="${2:-$(cd "$(dirname "$0")/../.." && pwd)/build/tools/plume}" W="${TMPDIR:-/tmp}/plume-bench-mpi-root"
mkdir -p $W
echo "load $(cut -d' ' -f1-3 /proc/loadavg)"
for r in 1 2 3; do
  for cfg in "2 0" "3 1" "2 1"; do
    set -- $cfg; rm -rf $W/c
    /usr/bin/time -o $W/cpu -f "%U %S" env PLUME_MPI_ROOT_SERVES_ONLY=$2 mpirun -n $1 --bind-to none $P bake $F --backend tbb --quiet --cache $W/c > $W/log 2>&1
    echo "n=$1 serves-only=$2: $(grep -o '[0-9.]* steps/s over all ranks ([0-9]* steps in [0-9.]* s)' $W/log)  cpu $(awk '{print $1+$2}' $W/cpu) s  $(grep -o 'busy .*' $W/log | tr '\n' ' ')"
  done
done
echo "load $(cut -d' ' -f1-3 /proc/loadavg)"
