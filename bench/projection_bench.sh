#!/bin/sh
# projection_bench.sh -- MIP, MinIP and average against the composite
# renderer without shadows on B1's volume (umbra_bench --dump), through
# `umbra render --stats`: the median ms_render of RUNS interleaved rounds,
# the median over the rounds of its ratio to composite none in the same
# round, and the samples taken.
#
# With a third argument `cpu`, the CPU time of the render alone instead,
# one thread, less exposed to other load on the machine: perf stat's
# task-clock of a 512x512 render less that of a 2x2 one (the load and the
# per-volume set-up), medians and ratios as above.
#
# usage: bench/projection_bench.sh [BUILD_DIR] [RUNS] [cpu]   (default build-bench, 5)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-"$(dirname "$here")/build-bench"}
runs=${2:-5}
cpu=${3:-}
[ -x "$build/bench/umbra_bench" ] || { echo "build umbra_bench first: bench/run.sh --help (or give the build folder)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$build/bench/umbra_bench" --dump "$tmp" >/dev/null
n=$(python3 -c "import os; print(round(os.path.getsize('$tmp/b1.raw') ** (1/3)))")
for r in $(seq "$runs"); do
  for m in none mip minip average; do
    if [ "$m" = none ]; then a="--shadows none"; else a="--mode $m"; fi
    cmd="$build/umbra render $tmp/b1.raw --raw $n,$n,$n,uint8 --tf $tmp/b1_tf.json $a -o $tmp/$m.png --quiet"
    if [ "$cpu" = cpu ]; then
      big=$(perf stat -x, -e task-clock $cmd --threads 1 --stats 2>"$tmp/big" | python3 -c "import json,sys; print(json.load(sys.stdin)['samples'])")
      perf stat -x, -e task-clock $cmd --threads 1 --size 2x2 2>"$tmp/small"
      echo "$m $(cut -d, -f1 "$tmp/big") $(cut -d, -f1 "$tmp/small") $big"
    else
      $cmd --threads 2 --stats |
        python3 -c "import json,sys; d = json.load(sys.stdin); print('$m', d['ms_render'], 0, d['samples'])"
    fi
  done
done | python3 -c "
import sys, statistics
t, n = {}, {}
for line in sys.stdin:
    m, ms, less, s = line.split(); t.setdefault(m, []).append(float(ms) - float(less)); n[m] = int(s)
for m in ('none', 'mip', 'minip', 'average'):
    ratio = statistics.median(a / b for a, b in zip(t[m], t['none']))
    print('%-8s %8.1f ms  %5.2fx none  %10d samples' % (m, statistics.median(t[m]), ratio, n[m]))
"
