#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The cluster bake's overhead (issue 17): the same file baked by one process (plume bake), by
# mpirun -n 1 and by mpirun -n 2 (--bind-to none), each into fresh caches (the first half of
# the steps, then all: the slope is the cost per step, the intercept the fixed cost), the
# configurations alternated over the repeats; then a rerun of each (every step from the cache),
# and the index derivation's cost per entry. Prints per configuration the medians: fixed cost,
# ms per step (outside: wall clock around the command; inside: plume's own), the ratio to one
# process and the overhead per step, the steps/s over all ranks, the ranks' busy share and the
# peak RSS per process (/usr/bin/time). Figures and the model built on them: docs/BENCHMARKS.md.
#
# tools/bench/bench_mpi_bake.sh [--build build] [--work DIR] [--repeats 3] [--particles N]
#   [--steps T] [--demo karman|synthetic] [--tag NAME]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="$here/build" work="${TMPDIR:-/tmp}/plume-bench-mpi" repeats=3 particles=300000 steps=20 demo=synthetic tag=""
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --repeats) repeats="$2"; shift 2 ;;
    --particles) particles="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --demo) demo="$2"; shift 2 ;;
    --tag) tag="$2"; shift 2 ;;
    *) echo "bench_mpi_bake: unknown argument $1" >&2; exit 2 ;;
  esac
done
plume="$build/tools/plume"
[ -x "$plume" ] || { echo "bench_mpi_bake: no $plume (build first)" >&2; exit 1; }
command -v mpirun >/dev/null || { echo "bench_mpi_bake: no mpirun (tools/setup.sh installs Open MPI)" >&2; exit 1; }
[ "$(id -u)" -eq 0 ] && export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_rmaps_base_oversubscribe=1
mkdir -p "$work"
data="$work/data-$demo-$particles-$steps"
file="$data/$demo.h5part"
if [ ! -f "$file" ]; then
  "$plume" demo "$demo" --particles "$particles" --steps "$steps" --quiet --out "$data" >/dev/null
fi
echo "bench_mpi_bake: $file ($demo, $particles particles x $steps steps, $(du -h "$file" | cut -f1)); $(nproc) cores; load $(cut -d' ' -f1-3 /proc/loadavg)"

# run NAME CACHE RANGE: one bake; prints "outer inner rate busy rss" (rss: the largest
# process's, KiB).
run() {
  local name="$1" cache="$2" log="$work/$1.log" t0 t1
  local cmd=("$plume" bake "$file" --steps "$3" --backend tbb --quiet --cache "$cache")
  # The outer /usr/bin/time counts the CPU of the command and every process it waited for (the
  # ranks are mpirun's children): on a machine others load, CPU seconds hold where wall
  # seconds swing 2x.
  local tm=(/usr/bin/time -o "$work/$1.cpu" -f "%U %S")
  t0=$(date +%s.%N)
  case "$name" in
    one) "${tm[@]}" /usr/bin/time -f "rss %M" "${cmd[@]}" >"$log" 2>&1 ;;
    mpi1) "${tm[@]}" mpirun -n 1 --bind-to none /usr/bin/time -f "rss %M" "${cmd[@]}" >"$log" 2>&1 ;;
    mpi2) "${tm[@]}" mpirun -n 2 --bind-to none /usr/bin/time -f "rss %M" "${cmd[@]}" >"$log" 2>&1 ;;
  esac
  t1=$(date +%s.%N)
  local inner rate busy rss cpu
  inner=$(sed -n 's/.* failed, in \([0-9.]*\) s.*/\1/p' "$log")
  rate=$(sed -n 's/.*: \([0-9.]*\) steps\/s over all ranks.*/\1/p' "$log")
  busy=$(sed -n 's/^ *\([0-9]*\) % of .*/\1/p' "$log")
  rss=$(sed -n 's/^rss \([0-9]*\)/\1/p' "$log" | sort -n | tail -1)
  cpu=$(awk '{print $1 + $2}' "$work/$1.cpu")
  grep -q "0 failed" "$log" || { cat "$log"; echo "bench_mpi_bake: $name failed" >&2; exit 1; }
  echo "$(echo "$t1 - $t0" | bc -l) $inner ${rate:--} ${busy:--} $rss $cpu"
}

median() { sort -n | awk '{v[NR]=$1} END {print (NR%2) ? v[(NR+1)/2] : (v[NR/2]+v[NR/2+1])/2}'; }

# Each configuration bakes the first half and the whole sequence into fresh caches: the slope
# between the two is the cost per step, the intercept the fixed cost (mpirun's start, MPI_Init,
# opening and planning), so the one does not pass for the other.
half=$(( steps / 2 ))
declare -A outer_half outer_all inner_half inner_all rerun_outer rerun_inner rates busys rsss cpu_half cpu_all cpu_rerun
for r in $(seq 1 "$repeats"); do
  for name in one mpi1 mpi2; do
    cache="$work/cache-$name"
    rm -rf "$cache"
    run "$name" "$cache" "0:$(( half - 1 ))" >"$work/row"; read -r o i _ _ _ c <"$work/row"
    outer_half[$name]+="$o "; inner_half[$name]+="$i "; cpu_half[$name]+="$c "
    rm -rf "$cache"
    run "$name" "$cache" "0:$(( steps - 1 ))" >"$work/row"; read -r o i rate busy rss c <"$work/row"
    outer_all[$name]+="$o "; inner_all[$name]+="$i "; cpu_all[$name]+="$c "; rates[$name]+="$rate "; busys[$name]+="$busy "; rsss[$name]+="$rss "
    run "$name" "$cache" "0:$(( steps - 1 ))" >"$work/row"; read -r o i _ _ _ c <"$work/row"
    rerun_outer[$name]+="$o "; rerun_inner[$name]+="$i "; cpu_rerun[$name]+="$c "
  done
done

# The median of a list of numbers ("-" for a list with none: one process has no ranks line).
med() {
  local v
  v=$(tr ' ' '\n' <<<"$1" | { grep -v '^-*$' || true; })
  if [ -z "$v" ]; then echo "-"; else median <<<"$v"; fi
}
calc() { echo "$1" | bc -l; }
label() { [ "$1" = one ] && echo "plume bake (1 process)" || echo "mpirun -n ${1#mpi} plume bake"; }
slope() { calc "1000 * ($(med "$2") - $(med "$1")) / ($steps - $half)"; }  # ms per step
printf "\n%-26s %10s %10s %9s %8s %9s %10s %9s %6s %8s\n" "fresh bake, $half and $steps steps" "fixed s" \
  "ms/step" "ratio" "+ms/step" "inside:" "ms/step" "steps/s" "busy%" "RSS MiB"
base=$(slope "${outer_half[one]}" "${outer_all[one]}")
for name in one mpi1 mpi2; do
  so=$(slope "${outer_half[$name]}" "${outer_all[$name]}") si=$(slope "${inner_half[$name]}" "${inner_all[$name]}")
  fixed=$(calc "$(med "${outer_half[$name]}") - $so * $half / 1000")
  printf "%-26s %10.2f %10.1f %9.3f %8.1f %9s %10.1f %9s %6s %8.0f\n" "$(label $name)" "$fixed" "$so" \
    "$(calc "$base / $so")" "$(calc "$so - $base")" "" "$si" "$(med "${rates[$name]}")" "$(med "${busys[$name]}")" \
    "$(calc "$(med "${rsss[$name]}") / 1024")"
done
printf "\n%-26s %10s %10s %9s\n" "rerun, $steps from the cache" "outside s" "inside s" "ratio"
base_i=$(med "${rerun_inner[one]}")
for name in one mpi1 mpi2; do
  printf "%-26s %10.2f %10.2f %9.3f\n" "$(label $name)" "$(med "${rerun_outer[$name]}")" "$(med "${rerun_inner[$name]}")" \
    "$(calc "$base_i / $(med "${rerun_inner[$name]}")")"
done
printf "\n%-26s %12s %12s %9s %12s %14s\n" "CPU (user+sys, all processes)" "fixed cpu-s" "cpu-ms/step" "ratio" "+cpu-ms/step" "rerun cpu-s"
base=$(slope "${cpu_half[one]}" "${cpu_all[one]}")
for name in one mpi1 mpi2; do
  sc=$(slope "${cpu_half[$name]}" "${cpu_all[$name]}")
  printf "%-26s %12.2f %12.1f %9.3f %12.1f %14.2f\n" "$(label $name)" "$(calc "$(med "${cpu_half[$name]}") - $sc * $half / 1000")" \
    "$sc" "$(calc "$base / $sc")" "$(calc "$sc - $base")" "$(med "${cpu_rerun[$name]}")"
done
bytes=$(du -sb "$work/cache-one" | cut -f1)
echo
echo "entries: $(( bytes / steps )) bytes per step on disk; input $(( $(stat -c %s "$file") / steps )) bytes per step"
# The index derivation: a bake of step 0 only, served from a cache of all steps, reads every
# density entry's trailer and meta for the summary; against the same on a cache of step 0 alone.
rm -rf "$work/cache-index1" && "$plume" bake "$file" --steps 0 --backend tbb --quiet --cache "$work/cache-index1" >/dev/null
idx_all="" idx_one=""
for r in $(seq 1 5); do
  idx_all+="$( { /usr/bin/time -f %e "$plume" bake "$file" --steps 0 --quiet --cache "$work/cache-one" >/dev/null; } 2>&1) "
  idx_one+="$( { /usr/bin/time -f %e "$plume" bake "$file" --steps 0 --quiet --cache "$work/cache-index1" >/dev/null; } 2>&1) "
done
a=$(med "$idx_all") b=$(med "$idx_one")
printf "index derivation: %.1f ms per entry (bake --steps 0 on %d entries %.3f s, on 1 entry %.3f s)\n" \
  "$(echo "1000 * ($a - $b) / ($steps - 1)" | bc -l)" "$steps" "$a" "$b"
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
