#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Issue 15 item 5: what a step costs as N grows. For each N (particles per step) a synthetic
# sequence (plume demo synthetic) is written once, baked into a fresh cache in the default
# compact form (plume bake --stats), played warm through the streaming cache at --fps with a
# budget of a quarter of the sequence's bytes, looping twice (plume play --headless), and one
# step rendered at 512^2 (plume render); the same sequence's vdb form (density + gradient) is
# baked and played the same way as the peer, for N <= --vdb-max. Prints one table row per N and
# form: read, bake, load and upload ms per step, bytes per step on disk and in memory, steps/s,
# stalls after the first step, peak RSS against the bound (budget x 1.25 + 300 MiB) and the bake's
# peak RSS (/usr/bin/time). Results: docs/BENCHMARKS.md.
#
# tools/bench/bench_scale.sh [--build build] [--work DIR] [--sizes 100000,1000000,10000000]
#   [--steps 24] [--fps 30] [--vdb-max 10000000]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="$here/build" work="${TMPDIR:-/tmp}/plume-bench-scale" sizes="100000,1000000,10000000" steps=24 fps=30
vdbmax=10000000
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --sizes) sizes="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --fps) fps="$2"; shift 2 ;;
    --vdb-max) vdbmax="$2"; shift 2 ;;
    *) echo "bench_scale: unknown argument $1" >&2; exit 2 ;;
  esac
done
plume="$build/tools/plume"
[ -x "$plume" ] || { echo "bench_scale: no $plume (build first)" >&2; exit 1; }
[ -x /usr/bin/time ] || { echo "bench_scale: needs /usr/bin/time (apt-get install time)" >&2; exit 1; }
mkdir -p "$work"
field() { sed -n "s/$1/\\1/p" "$2" | head -1; }  # first capture of a sed pattern in a file
echo "bench_scale: $(nproc) cores; load $(cut -d' ' -f1-3 /proc/loadavg); $steps steps per N; play at $fps steps/s"
printf '%-9s %-5s %8s %8s %8s %9s %9s %9s %8s %7s %9s %9s %9s\n' N form "read ms" "bake ms" "load ms" \
  "upload ms" "disk MiB" "mem MiB" "steps/s" stalls "RSS MiB" "bound MiB" "bake RSS"
IFS=, read -r -a list <<<"$sizes"
for n in "${list[@]}"; do
  data="$work/syn-$n-$steps"
  file="$data/synthetic.h5part"
  [ -f "$file" ] || "$plume" demo synthetic --particles "$n" --steps "$steps" --quiet --out "$data" >/dev/null
  for form in u16 vdb; do
    if [ "$form" = vdb ] && [ "$n" -gt "$vdbmax" ]; then continue; fi
    extra=(--volume-format "$form"); [ "$form" = vdb ] && extra+=(--gradient)
    cache="$work/cache-$n-$steps-$form"
    rm -rf "$cache"
    log="$work/log-$n-$form"
    /usr/bin/time -v -o "$log.time" "$plume" bake "$file" --cache "$cache" --backend tbb --stats --quiet \
      "${extra[@]}" >"$log.bake" 2>&1
    # Per-step means of the --stats columns: read s, bake s.
    read -r readMs bakeMs < <(awk '$1 ~ /^[0-9]+$/ && NF >= 10 { r += $3; b += $4; k++ }
      END { if (k) printf "%.1f %.1f\n", 1e3 * r / k, 1e3 * b / k; else print "- -" }' "$log.bake")
    written=$(sed -n 's/.*; \([0-9.]*\) \([KMGT]*i*B\) written.*/\1 \2/p' "$log.bake" | head -1 |
      awk '{ f = $2 == "B" ? 1 / 1048576 : $2 == "KiB" ? 1 / 1024 : $2 == "GiB" ? 1024 : $2 == "TiB" ? 1048576 : 1;
             printf "%.3f", $1 * f }')
    bakeRss=$(awk '/Maximum resident/ { printf "%.0f", $NF / 1024 }' "$log.time")
    budget=$(awk -v w="$written" 'BEGIN { printf "%.0f", w / 4 < 1 ? 1 : w / 4 }')
    "$plume" play "$file" --headless --fps "$fps" --loop --memory "${budget}MiB" --cache "$cache" --backend tbb \
      "${extra[@]}" >"$log.play" 2>&1 || true
    sps=$(field '.*(\([0-9.]*\) steps\/s;.*' "$log.play")
    stalls=$(field '.*; \([0-9]*\) after the first step.*' "$log.play")
    loadMs=$(field '.*loaded from disk (\([0-9.]*\) ms each).*' "$log.play")
    memMiB=$(field '.*steps *\([0-9.]*\) MiB each on average.*' "$log.play")
    rss=$(field '.*peak RSS \([0-9.]*\) MiB.*' "$log.play")
    bound=$(awk -v b="$budget" 'BEGIN { printf "%.0f", b * 1.25 + 300 }')
    "$plume" render "$file" --step $((steps / 2)) --size 512x512 --shading phong --cache "$cache" --backend tbb \
      --volume-format "$form" -o "$work/frame-$n-$form.png" >"$log.render" 2>&1 || true
    upload=$(awk '/upload [0-9.]+ s/ { for (i = 1; i <= NF; ++i) if ($i == "upload") { printf "%.1f", 1e3 * $(i + 1); exit } }' "$log.render")
    disk=$(awk -v w="$written" -v s="$steps" 'BEGIN { printf "%.2f", w / s }')
    printf '%-9s %-5s %8s %8s %8s %9s %9s %9s %8s %7s %9s %9s %9s\n' "$n" "$form" "$readMs" "$bakeMs" "${loadMs:--}" \
      "${upload:--}" "$disk" "${memMiB:--}" "${sps:--}" "${stalls:--}" "${rss:--}" "$bound" "$bakeRss"
  done
done
echo "logs: $work/log-*"
