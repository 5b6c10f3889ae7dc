#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Playback benchmark (issue 5): a demo sequence (default 200 steps of 1M particles, written once,
# never kept in git) through `plume play --headless` at 30 steps/s with --memory at about a
# quarter of what all its baked steps need: cold (nothing baked), then with the disk cache warm:
# with prefetch, without prefetch, and with every step preloaded in memory. Logs and a summary go
# to WORK_DIR. Usage: tools/bench/bench_play.sh [BUILD_DIR] [WORK_DIR] [PARTICLES] [STEPS]
set -euo pipefail
build=${1:-build}
work=${2:-/tmp/plume-bench-play}
particles=${3:-1000000}
steps=${4:-200}
fps=30
plume="$build/tools/plume"
mkdir -p "$work"
file="$work/karman.h5part"
if [ ! -f "$file" ]; then
  echo "writing the demo ($particles particles, $steps steps) ..."
  /usr/bin/time -f "demo: %e s, peak RSS %M kB" "$plume" demo karman --particles "$particles" \
    --steps "$steps" --quiet --out "$work"
fi

# Sizing pass: bake every step once into a throwaway cache to learn what they all need in memory.
rm -rf "$work/probe"
probe=$("$plume" play "$file" --headless --fps 1000 --memory 64GiB --cache "$work/probe" --backend tbb)
total_mib=$(sed -n 's/.*MiB each on average; \([0-9.]*\) MiB for.*/\1/p' <<<"$probe")
budget_mib=$(awk -v t="$total_mib" 'BEGIN { printf "%d", t / 4 + 0.5 }')
preload_mib=$(awk -v t="$total_mib" 'BEGIN { printf "%d", t * 1.05 + 64 }')
rm -rf "$work/probe"
echo "all $steps steps need $total_mib MiB baked: budget ${budget_mib}MiB (a quarter)"

cache="$work/cache"
rm -rf "$cache"
run() {  # name, extra flags
  local name=$1; shift
  echo "== $name: plume play --headless --fps $fps $*   (load average $(cut -d' ' -f1 /proc/loadavg))"
  "$plume" play "$file" --headless --fps "$fps" --backend tbb --cache "$cache" --stats "$@" \
    >"$work/$name.log" 2>"$work/$name.err" || true
  sed -n '/^played/,$p' "$work/$name.log"
}
{
  echo "# $(date -u +%F) $(nproc) CPUs; load average $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "# $particles particles x $steps steps ($total_mib MiB baked in all); budget ${budget_mib}MiB"
  run cold --memory "${budget_mib}MiB"
  run warm-prefetch --memory "${budget_mib}MiB"
  run warm-no-prefetch --memory "${budget_mib}MiB" --no-prefetch
  run warm-preloaded --memory "${preload_mib}MiB" --preload
  # Peak RSS follows the budget, not the length played: twice round the loop, and half the budget.
  run warm-prefetch-loop --memory "${budget_mib}MiB" --loop
  run warm-prefetch-half --memory "$((budget_mib / 2))MiB"
} | tee "$work/summary.txt"
