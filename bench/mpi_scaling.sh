#!/bin/sh
# mpi_scaling.sh -- umbra-mpi's strong scaling on this machine: B1's volume
# (umbra_bench --dump, read by each rank as headerless raw, only its brick)
# with --shadows none and lightvolume at 512x512, one thread a rank, under
# mpirun -np 1, 2 and (oversubscribed on two cores) 4 and 8, beside umbra
# render with one thread (and, for lightvolume, with --simd scalar: a
# brick render is scalar code only). Per run, from --stats: the slowest
# rank's load, render and composite times, the total, IceT's bytes sent
# summed over the ranks and the largest peak RSS; for lightvolume also the
# slowest rank's light sweep, the longest wait in it for the ranks nearer
# the light (MPI_Recv) and the sweep's bytes sent summed over the ranks.
# The median of RUNS runs each.
#
# usage: bench/mpi_scaling.sh [BUILD_DIR] [RUNS]   (default build-mpi, 3)
set -eu
export HWLOC_COMPONENTS=-gl     # see tests/mpi/run_compare.sh
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-"$(dirname "$here")/build-mpi"}
runs=${2:-3}
[ -x "$build/umbra-mpi" ] || { echo "no $build/umbra-mpi: configure with -DUMBRA_MPI=ON (scripts/setup-mpi.sh)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$build/bench/umbra_bench" --dump "$tmp" >/dev/null
n=$(python3 -c "import os; print(round(os.path.getsize('$tmp/b1.raw') ** (1/3)))")
opts="--raw $n,$n,$n,uint8 --tf $tmp/b1_tf.json --size 512x512 --threads 1 --view 30,20 --quiet"
single() {   # LABEL OPTIONS...
  label=$1; shift
  for r in $(seq "$runs"); do
    "$build/umbra" render "$tmp/b1.raw" $opts "$@" -o "$tmp/s.png" --stats |
      python3 -c "import json,sys; d=json.load(sys.stdin); print(d['ms_total'], d['ms_light'], d['peak_rss_mib'])"
  done | python3 -c "
import sys, statistics
rows = [[float(v) for v in l.split()] for l in sys.stdin]
print('%-17s total %8.1f ms  light %7.1f                                      peak %6.1f MiB' %
      ('$label', statistics.median(r[0] for r in rows), statistics.median(r[1] for r in rows), max(r[2] for r in rows)))"
}
for shadows in none lightvolume; do
  echo "B1 ${n}^3 uint8, --shadows $shadows, 512x512, one thread a rank; median of $runs"
  single "umbra render" --shadows $shadows
  [ "$shadows" = lightvolume ] && single "  --simd scalar" --shadows $shadows --simd scalar
  for np in 1 2 4 8; do
    for r in $(seq "$runs"); do
      mpirun --oversubscribe --allow-run-as-root -np "$np" "$build/umbra-mpi" render "$tmp/b1.raw" $opts \
        --shadows $shadows -o "$tmp/m.png" --stats | python3 -c "
import json, sys
d = [json.loads(l) for l in sys.stdin]
print(max(x['ms_load'] for x in d), max(x['ms_render'] for x in d), max(x['ms_composite'] for x in d),
      max(x['ms_total'] for x in d), sum(x['icet_bytes_sent'] for x in d), max(x['peak_rss_mib'] for x in d),
      max(x['ms_light'] for x in d), max(x['ms_light_wait'] for x in d), sum(x['light_bytes_sent'] for x in d))"
    done | python3 -c "
import sys, statistics
rows = [[float(v) for v in l.split()] for l in sys.stdin]
m = [statistics.median(r[i] for r in rows) for i in range(9)]
line = ('umbra-mpi -np %-3s total %8.1f ms  load %6.1f  render %7.1f  composite %6.1f  IceT %7.2f MiB  peak %6.1f MiB'
        % ('$np', m[3], m[0], m[1], m[2], m[4] / 2**20, max(r[5] for r in rows)))
if '$shadows' == 'lightvolume':
    line += '  light %7.1f  wait %7.1f  sent %6.2f MiB' % (m[6], m[7], m[8] / 2**20)
print(line)"
  done
done
