#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Playback against ParaView 5.11 (issue 5), one script, one machine, one file: the first STEPS
# steps of the 1M-particle Kármán sequence that tools/bench/bench_play.sh writes, through
#   - ParaView: pvbatch under Xvfb, H5Part reader, GaussianResampling to GRID^3 at Plume's kernel
#     radius, a volume render per step (tools/bench/paraview_play.py): seconds per step, RSS
#     after every step (its animation geometry cache is on, as by default);
#   - Plume, cold (fresh disk cache: read + bake + store per step) and warm (from the disk cache),
#     `plume play --headless` as fast as it goes, and `plume render` (bake + draw + PNG) cold:
#     seconds per step and peak RSS.
# Prints the ratio per step and the sequence extrapolated. ParaView is a peer, not a dependency:
# it is installed here (Debian: paraview, python3-paraview, xvfb), not by tools/setup.sh.
# Usage: tools/bench/bench_paraview.sh [BUILD_DIR] [WORK_DIR] [STEPS] [GRID] [PLUME_STEPS]
# (ParaView plays STEPS steps, default 3; Plume PLUME_STEPS, default 20, so that its start-up
# does not dominate.)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build=${1:-build}
work=${2:-/tmp/plume-bench-play}
steps=${3:-3}
grid=${4:-128}
plume_steps=${5:-20}
plume="$build/tools/plume"
file="$work/karman.h5part"

source "$here/paraview_env.sh"
paraview_install

if [ ! -f "$file" ]; then
  mkdir -p "$work"
  echo "writing the demo (1M particles, 200 steps) ..."
  "$plume" demo karman --particles 1000000 --steps 200 --quiet --out "$work"
fi
total_steps=$("$plume" info "$file" --json | python3 -c 'import json,sys; d = json.load(sys.stdin); print((d[0] if isinstance(d, list) else d)["steps"])')
last=$((plume_steps - 1))
load() { cut -d' ' -f1 /proc/loadavg; }

if [ "${SKIP_PLUME:-0}" != 1 ]; then  # SKIP_PLUME=1: keep the Plume logs of the last run
# Plume, cold: a fresh disk cache, read + bake (density, the default scene's gradient) + store.
cache="$work/pv-compare-cache"
rm -rf "$cache"
echo "== plume play cold, steps 0:$last (load $(load))"
/usr/bin/time -f "%e s wall, peak RSS %M kB" -o "$work/plume-cold.time" \
  "$plume" play "$file" --headless --fps 1000 --steps "0:$last" --cache "$cache" --backend tbb --gradient \
  --memory 256MiB >"$work/plume-cold.log"
radius=$(sed -n 's/.* r = \([0-9.eE+-]*\).*/\1/p' "$work/plume-cold.log" | head -1)
echo "   $(cat "$work/plume-cold.time"); kernel radius r = $radius"
echo "== plume play warm, steps 0:$last (load $(load))"
/usr/bin/time -f "%e s wall, peak RSS %M kB" -o "$work/plume-warm.time" \
  "$plume" play "$file" --headless --fps 1000 --steps "0:$last" --cache "$cache" --backend tbb --gradient \
  --memory 256MiB >"$work/plume-warm.log"
echo "   $(cat "$work/plume-warm.time")"
rm -rf "$cache"
echo "== plume render cold (bake + draw 512^2 + PNG), steps 0:$last (load $(load))"
rm -rf "$work/pv-compare-frames"
/usr/bin/time -f "%e s wall, peak RSS %M kB" -o "$work/plume-render.time" \
  "$plume" render "$file" --steps "0:$last" --size 512x512 --cache "$cache" -o "$work/pv-compare-frames/" \
  >"$work/plume-render.log" 2>&1
echo "   $(cat "$work/plume-render.time")"
rm -rf "$cache"
fi
radius=$(sed -n 's/.* r = \([0-9.eE+-]*\).*/\1/p' "$work/plume-cold.log" | head -1)

echo "== ParaView 5.11 pvbatch, GaussianResampling ${grid}^3 at r = $radius + volume render (load $(load))"
/usr/bin/time -f "%e s wall, peak RSS %M kB" -o "$work/paraview.time" \
  "${paraview_batch_cmd[@]}" "$here/paraview_play.py" "$file" "$radius" "$steps" "$grid" \
  "$work/paraview" 2>"$work/paraview.err" | tee "$work/paraview.jsonl"
echo "   $(cat "$work/paraview.time")"

python3 - "$work" "$steps" "$total_steps" "$plume_steps" <<'EOF'
import json, re, sys
work, steps, total, plume_steps = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
def timed(name):
    m = re.match(r"([0-9.]+) s wall, peak RSS ([0-9]+) kB", open(f"{work}/{name}.time").read())
    return float(m.group(1)), int(m.group(2)) / 1024
rows = [json.loads(l) for l in open(f"{work}/paraview.jsonl") if l.startswith("{")]
summary = [r for r in rows if r.get("summary")][0]
pv = summary["seconds_per_step"]
print(f"\nParaView: {pv:.2f} s per step (read + resample + render), RSS growth "
      f"{summary['rss_growth_mib_per_step']:.1f} MiB per step, peak {summary['peak_rss_mib']:.0f} MiB; "
      f"{total} steps extrapolated: {pv * total / 60:.1f} min, "
      f"{summary['peak_rss_mib'] + summary['rss_growth_mib_per_step'] * (total - steps):.0f} MiB")
for name, what in (("plume-cold", "play, cold (read + bake + store)"), ("plume-warm", "play, warm (disk cache)"),
                   ("plume-render", "render, cold (bake + draw + PNG)")):
    wall, rss = timed(name)
    per = wall / plume_steps
    print(f"Plume {what}: {per:.3f} s per step incl. start-up, peak RSS {rss:.0f} MiB; "
          f"ParaView / Plume = {pv / per:.0f}x")
EOF
