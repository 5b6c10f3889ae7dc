#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Damages cache entries the way disks, copies and other programs do, and checks that plume
# never serves them: N rounds, each one mutation of a pristine entry (one bit flipped, a byte
# range zeroed or randomised, truncated, extended, a length field of the trailer changed),
# then `plume play` of that step under a small memory budget. Reports per kind: exit codes,
# how many were refused with a warning and rebaked, how many were served as they were (the
# damaged bytes used), the worst wall time and peak RSS. Run it with an older build as PLUME
# to compare (docs/BENCHMARKS.md).
#   tools/reliability/damage_cache.sh [PLUME] [ROUNDS] [PARTICLES]
set -euo pipefail
plume="${1:-build/tools/plume}"
rounds="${2:-200}"
particles="${3:-200000}"
work="$(mktemp -d /tmp/plume-damage.XXXXXX)"
trap 'rm -rf "$work"' EXIT

"$plume" demo karman --particles "$particles" --steps 2 --quiet --out "$work" >/dev/null
file="$work/karman.h5part"
cache="$work/cache"
"$plume" bake "$file" --gradient --backend tbb --quiet --cache "$cache" >/dev/null
entry="$(find "$cache" -name 'step000001.density.vdb')"
cp "$entry" "$work/pristine"
size=$(stat -c %s "$work/pristine")
echo "damage_cache: $rounds rounds on $entry ($size bytes; $particles particles per step)"

python3 - "$work/pristine" "$entry" "$rounds" "$plume" "$file" "$cache" <<'EOF'
import os, random, subprocess, sys, time, collections
pristine, entry, rounds, plume, src, cache = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4], sys.argv[5], sys.argv[6]
good = open(pristine, 'rb').read()
rng = random.Random(12)
play = [plume, 'play', src, '--headless', '--steps', '1', '--frames', '1', '--gradient', '--memory', '64MiB',
        '--no-prefetch', '--cache', cache]
kinds = ['flip', 'zero', 'random', 'truncate', 'extend', 'length']
stats = collections.defaultdict(lambda: {'n': 0, 'refused': 0, 'served': 0, 'rc': collections.Counter(), 'wall': 0.0, 'rss': 0})
for r in range(rounds):
    kind = kinds[r % len(kinds)]
    b = bytearray(good)
    if kind == 'flip':
        i = rng.randrange(len(b)); b[i] ^= 1 << rng.randrange(8)
    elif kind == 'zero':
        i = rng.randrange(len(b)); n = rng.randrange(1, 4096); b[i:i + n] = bytes(len(b[i:i + n]))
    elif kind == 'random':
        i = rng.randrange(len(b)); n = rng.randrange(1, 512); b[i:i + n] = os.urandom(len(b[i:i + n]))
    elif kind == 'truncate':
        b = b[:rng.randrange(len(b))]
    elif kind == 'extend':
        b += os.urandom(rng.randrange(1, 100000))
    elif kind == 'length':
        off = len(b) - 48 + rng.choice([16, 24])
        b[off:off + 8] = rng.randrange(1 << 40).to_bytes(8, 'little')
    open(entry, 'wb').write(b)
    t0 = time.time()
    p = subprocess.run(['/usr/bin/time', '-f', '%M'] + play, capture_output=True, text=True)
    wall = time.time() - t0
    rss = int(p.stderr.strip().splitlines()[-1]) if p.stderr.strip() else 0
    s = stats[kind]
    s['n'] += 1; s['rc'][p.returncode] += 1; s['wall'] = max(s['wall'], wall); s['rss'] = max(s['rss'], rss)
    if 'unusable cache entry' in p.stderr: s['refused'] += 1
    if open(entry, 'rb').read() == bytes(b):
        s['served'] += 1  # not replaced: the damaged bytes were used
    elif r % 25 == 0:  # the rebaked entry is served as it is
        q = subprocess.run(play, capture_output=True, text=True)
        if q.returncode != 0 or 'unusable' in q.stderr:
            print(f'round {r} ({kind}): the rebaked entry is not served: {q.stderr}', file=sys.stderr); sys.exit(1)
print(f"{'kind':10} {'rounds':>6} {'refused':>8} {'served':>7} {'exit codes':>16} {'worst wall s':>13} {'peak RSS MiB':>13}")
for k in kinds:
    s = stats[k]
    print(f"{k:10} {s['n']:6d} {s['refused']:8d} {s['served']:7d} {str(dict(s['rc'])):>16} {s['wall']:13.2f} {s['rss'] / 1024:13.1f}")
bad = sum(s['n'] - s['refused'] for s in stats.values())
served = sum(s['served'] for s in stats.values())
print(f"damage_cache: {rounds - bad} of {rounds} damaged entries refused and rebaked; {served} served as they were" +
      ("" if bad == 0 else f"; {bad} not refused"))
sys.exit(1 if bad else 0)
EOF
