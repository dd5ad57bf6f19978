#!/bin/sh
# projection_bench.sh -- MIP, MinIP and average against the composite
# renderer without shadows on B1's volume (umbra_bench --dump), through
# `umbra render --stats`: the median ms_render of RUNS interleaved rounds,
# the median over the rounds of its ratio to composite none in the same
# round, and the samples taken.
#
# usage: bench/projection_bench.sh [BUILD_DIR] [RUNS]   (default build-bench, 5)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-"$(dirname "$here")/build-bench"}
runs=${2:-5}
[ -x "$build/bench/umbra_bench" ] || { echo "build umbra_bench first: bench/run.sh --help (or give the build folder)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$build/bench/umbra_bench" --dump "$tmp" >/dev/null
n=$(python3 -c "import os; print(round(os.path.getsize('$tmp/b1.raw') ** (1/3)))")
for r in $(seq "$runs"); do
  for m in none mip minip average; do
    if [ "$m" = none ]; then a="--shadows none"; else a="--mode $m"; fi
    "$build/umbra" render "$tmp/b1.raw" --raw "$n,$n,$n,uint8" --tf "$tmp/b1_tf.json" $a --threads 2 \
      -o "$tmp/$m.png" --quiet --stats |
      python3 -c "import json,sys; d = json.load(sys.stdin); print('$m', d['ms_render'], d['samples'])"
  done
done | python3 -c "
import sys, statistics
t, n = {}, {}
for line in sys.stdin:
    m, ms, s = line.split(); t.setdefault(m, []).append(float(ms)); n[m] = int(s)
for m in ('none', 'mip', 'minip', 'average'):
    ratio = statistics.median(a / b for a, b in zip(t[m], t['none']))
    print('%-8s %8.1f ms  %5.2fx none  %10d samples' % (m, statistics.median(t[m]), ratio, n[m]))
"
