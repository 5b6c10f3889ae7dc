#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Particles as spheres (issue 8) against ParaView 5.11's Point Gaussian representation, one
# script, one machine, one file: STEPS steps of the 1M-particle Kármán demo, coloured by speed,
# at the same sphere radius and image size, both on llvmpipe (ParaView under Xvfb, Plume
# headless EGL). Prints both sides and the ratios. ParaView is a peer, not a dependency: it is
# installed here (tools/bench/paraview_env.sh), never by tools/setup.sh.
# Usage: tools/bench/bench_spheres.sh [BUILD_DIR] [WORK_DIR] [STEPS] [PARTICLES]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build=${1:-build}
work=${2:-/tmp/plume-bench-spheres}
steps=${3:-4}
particles=${4:-1000000}
plume="$build/tools/plume"
file="$work/karman.h5part"
size_w=800 size_h=600

source "$here/paraview_env.sh"
paraview_install

if [ ! -f "$file" ]; then
  mkdir -p "$work"
  echo "writing the demo ($particles particles, $steps steps) ..."
  "$plume" demo karman --particles "$particles" --steps "$steps" --quiet --out "$work"
fi
load() { cut -d' ' -f1 /proc/loadavg; }

echo "== Plume (load $(load))"
/usr/bin/time -f "%e s wall, peak RSS %M kB" -o "$work/plume.time" \
  "$build/tools/plume_bench_spheres" "$file" --steps "$steps" --size "${size_w}x${size_h}" | tee "$work/plume.log"
echo "   process: $(cat "$work/plume.time")"
# The radius Plume drew with (half the mean spacing, (V/N)^(1/3) / 2), for ParaView too.
radius=$(sed -n 's/.*sphere radius \([0-9.eE+-]*\).*/\1/p' "$work/plume.log" | head -1)
echo "== ParaView 5.11 pvbatch, Point Gaussian (Sphere) radius $radius (load $(load))"
/usr/bin/time -f "%e s wall, peak RSS %M kB" -o "$work/paraview.time" \
  "${paraview_batch_cmd[@]}" "$here/paraview_spheres.py" "$file" "$radius" "$steps" "$size_w" "$size_h" speed \
  "$work/paraview-spheres.png" 5 | tee "$work/paraview.log"
echo "   process: $(cat "$work/paraview.time")"

python3 - "$work/plume.log" "$work/paraview.log" <<'PY'
import json, re, sys
plume = dict(kv.split("=") for kv in open(sys.argv[1]).read().split("RESULT ")[1].split())
pv = json.loads([l for l in open(sys.argv[2]) if l.startswith("{")][-1])
p = {k: float(v) for k, v in plume.items()}
print(f"first render   Plume {p['first']:.3f} s   ParaView {pv['first_s']:.3f} s   ratio {pv['first_s'] / p['first']:.1f}x")
print(f"re-render      Plume {p['rerender']:.3f} s   ParaView {pv['rerender_s']:.3f} s   ratio {pv['rerender_s'] / p['rerender']:.1f}x")
if pv["change_s"]:
    print(f"step change    Plume {p['change']:.3f} s   ParaView {pv['change_s']:.3f} s   ratio {pv['change_s'] / p['change']:.1f}x")
print(f"peak RSS       Plume {p['rss_mib']:.0f} MiB   ParaView {pv['peak_rss_mib']:.0f} MiB")
print(f"spheres/s      Plume {p['n'] / p['rerender']:.3g}   ParaView {pv['points'] / pv['rerender_s']:.3g}")
PY
