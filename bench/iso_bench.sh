#!/bin/sh
# iso_bench.sh -- --mode iso (shadows none and raymarch) against the
# composite renderer without shadows on the same view of the bonsai
# (../shared/data beside the checkout), through `umbra render --stats`:
# the median ms_render (+ ms_light: lightvolume's grid, built anew in
# every process) of RUNS interleaved rounds and its ratio to composite
# none in the same rounds.
#
# usage: bench/iso_bench.sh [BUILD_DIR] [RUNS]   (default build, 5)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
top=$(dirname "$here")
build=${1:-"$top/build"}
runs=${2:-5}
vol=$top/../shared/data/bonsai/bonsai.vti
[ -x "$build/umbra" ] || { echo "no $build/umbra: build it first (or give the build folder)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
view="--tf $top/docs/gallery/tf/bonsai.json --view-dir 0.4,-0.3,1 --up 0,1,0 --size 512x512 --threads 2"
for r in $(seq "$runs"); do
  for m in composite iso-none iso-raymarch iso-lightvolume; do
    case $m in
      composite) a="--shadows none" ;;
      iso-none) a="--mode iso --iso 45 --shadows none" ;;
      iso-raymarch) a="--mode iso --iso 45 --shadows raymarch" ;;
      iso-lightvolume) a="--mode iso --iso 45 --shadows lightvolume" ;;
    esac
    "$build/umbra" render "$vol" $view $a -o "$tmp/$m.png" --quiet --stats |
      python3 -c "import json,sys; d = json.load(sys.stdin); print('$m', d['ms_render'] + d['ms_light'])"
  done
done | python3 -c "
import sys, statistics
t = {}
for line in sys.stdin:
    m, ms = line.split(); t.setdefault(m, []).append(float(ms))
base = statistics.median(t['composite'])
for m in ('composite', 'iso-none', 'iso-raymarch', 'iso-lightvolume'):
    med = statistics.median(t[m])
    print('%-13s %8.1f ms  %5.2fx composite none' % (m, med, med / base))
"
