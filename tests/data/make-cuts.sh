#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Makes the three cut-down copies in tests/data from the full files (README.md says where
# those come from): sim/droplets.{h5md,h5part}, the first K frames of the LAMMPS droplet run,
# and real/jet.h5part, the first N particles of pv-meshless's jet. Cut with the HDF5 C API
# (h5cut.c), then rewritten compactly by h5repack, which keeps chunking, filters and
# attributes. Checks that every value kept equals the original's and prints how the headers
# differ (frame or particle counts only). Needs hdf5-tools and h5cc (libhdf5-dev); no Python.
#   bash tests/data/make-cuts.sh FOLDER [K=4] [N=10000]
# FOLDER holds sim/droplets.h5md, sim/droplets.h5part and real/jet.h5part, as written.
set -euo pipefail
src=${1:?usage: make-cuts.sh FOLDER_WITH_sim/_AND_real/ [K] [N]}
keep=${2:-4} rows=${3:-10000}
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
(cd "$work" && h5cc -O2 -o h5cut "$here/h5cut.c")

cut() {  # cut MODE COUNT RELATIVE-PATH
  cp "$src/$3" "$work/cut.h5" && chmod u+w "$work/cut.h5"
  "$work/h5cut" "$1" "$work/cut.h5" "$2"
  rm -f "$work/packed.h5" && h5repack "$work/cut.h5" "$work/packed.h5"
  install -m 644 "$work/packed.h5" "$here/$3"
}
# values SLAB FILE DATASET: the data of a hyperslab, as h5dump prints it
values() { h5dump -d "$3" $1 -y -w 0 "$2" | sed -n '/DATA {/,/}/p'; }
same() {  # same DATASET [SLAB]: original and cut agree
  local a b
  a=$(values "${2:-}" "$orig" "$1" | md5sum) b=$(values "${2:-}" "$copy" "$1" | md5sum)
  [ "$a" = "$b" ] && [ "$(values "${2:-}" "$copy" "$1" | wc -l)" -gt 2 ] || { echo "differs: $1 $2" >&2; exit 1; }
}
header() { h5dump -H -p "$@" | grep -v '^HDF5 \|SIZE [0-9]\|OFFSET'; }

mkdir -p "$here/sim" "$here/real"
cut frames "$keep" sim/droplets.h5md
cut frames "$keep" sim/droplets.h5part
cut rows "$rows" real/jet.h5part

orig=$src/sim/droplets.h5md copy=$here/sim/droplets.h5md
for ((t = 0; t < keep; ++t)); do
  for d in position velocity; do same "/particles/all/$d/value" "-s $t,0,0 -c 1,21883,3"; done
  for d in id species kinetic_energy; do same "/particles/all/$d/value" "-s $t,0 -c 1,21883"; done
  for d in box/edges id position; do same "/particles/all/$d/time" "-s $t -c 1"; done
  h5diff -q "$src/sim/droplets.h5part" "$here/sim/droplets.h5part" "/Step#$t" "/Step#$t"
done
orig=$src/real/jet.h5part copy=$here/real/jet.h5part
for d in $(h5ls "$copy/Step#0" | awk '{print $1}'); do same "/Step#0/$d" "-s 0 -c $rows"; done
echo "kept values identical to the originals (frames 0..$((keep - 1)), jet rows 0..$((rows - 1)))"

echo "--- droplets.h5md header, original < > cut"
diff <(header "$src/sim/droplets.h5md") <(header "$here/sim/droplets.h5md") | grep '^[<>]' | sort | uniq -c || true
echo "--- droplets.h5part: kept steps' headers differ from the original's in nothing"
for ((t = 0; t < keep; ++t)); do
  diff <(header -g "/Step#$t" "$src/sim/droplets.h5part") <(header -g "/Step#$t" "$here/sim/droplets.h5part")
done
h5dump -a NumSteps "$here/sim/droplets.h5part" | grep -A1 'DATA {' | tail -1
echo "--- jet.h5part header, original < > cut"
diff <(header "$src/real/jet.h5part") <(header "$here/real/jet.h5part") | grep '^[<>]' | sort | uniq -c || true
ls -l "$here/sim" "$here/real/jet.h5part"
