#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Steps too large for --memory, baked in slabs: one process against mpirun -n 2 (every rank the
# same --memory; the slabs of each step spread over the ranks), in one run: wall time and its
# ratio, peak RSS of each process, and whether the entries are equal byte for byte.
# Usage: bench_mpi_slabs.sh FILE STEPS MEMORY [PLUME]  (e.g. a 1e7 file of `plume demo synthetic`,
# 0:3, 512MiB)
set -uo pipefail
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
F=$1 STEPS=$2 MEM=$3
P="${4:-$(cd "$(dirname "$0")/../.." && pwd)/build/tools/plume}" W="${TMPDIR:-/tmp}/plume-bench-mpi-slabs"
mkdir -p $W
echo "$F steps $STEPS --memory $MEM; load $(cut -d' ' -f1-3 /proc/loadavg)"
declare -A wall
for run in one two; do
  c=$W/cache-$run; rm -rf $c
  if [ $run = one ]; then
    /usr/bin/time -f "%e %M" -o $W/t $P bake $F --steps $STEPS --memory $MEM --backend tbb --stats --cache $c > $W/log-$run 2>&1
    rss="$(awk '{printf "%.0f", $2/1024}' $W/t)"
  else
    /usr/bin/time -f "%e %M" -o $W/t mpirun -n 2 --bind-to none /usr/bin/time -f "rank-rss %M" $P bake $F --steps $STEPS --memory $MEM --backend tbb --stats --cache $c > $W/log-$run 2>&1
    rss="$(grep -o 'rank-rss [0-9]*' $W/log-$run | awk '{printf "%.0f ", $2/1024}')"
  fi
  wall[$run]=$(awk '{print $1}' $W/t)
  echo "$run: wall ${wall[$run]} s, peak RSS $rss MiB; $(grep -E '^baked' $W/log-$run)"
  grep -E "streamed within" $W/log-$run | head -1
  grep -E "ranks    2:|busy" $W/log-$run
done
same=0 differ=0
for e in $(cd $W/cache-one && find . -name '*.bin' -o -name '*.vdb'); do
  if cmp -s $W/cache-one/$e $W/cache-two/$e; then same=$((same+1)); else differ=$((differ+1)); fi
done
echo "2 ranks / 1 process wall: $(awk -v a=${wall[two]} -v b=${wall[one]} 'BEGIN {printf "%.2f", a/b}'); entries equal byte for byte: $same, differ: $differ (a .vdb differs in its UUID); load $(cut -d' ' -f1-3 /proc/loadavg)"
