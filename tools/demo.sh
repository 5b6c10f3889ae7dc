#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The main job on the built-in demo: the viewer when there is a display, else headless frames.
# Usage: bash tools/demo.sh [NAME]   (karman, jet or dambreak; default karman)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
plume="$here/build/tools/plume"
name="${1:-karman}"
if [ -n "${DISPLAY:-}" ]; then
  exec "$plume" view --demo "$name" --play
fi
out="plume-$name-frames"
echo "plume: no display (DISPLAY is not set): rendering the $name demo to $out/ instead of opening the viewer"
"$plume" render --demo "$name" --steps 0:59 --size 640x400 --shading gooch --silhouettes \
  --emphasis 0.2,0.6,0.5,0.05 -o "$out"
echo "plume: wrote $(ls "$out" | wc -l) frames to $out/ (any image viewer opens them)"
