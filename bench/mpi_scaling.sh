#!/bin/sh
# mpi_scaling.sh -- umbra-mpi's strong scaling on this machine, one thread a
# rank, each rank reading only its brick of a headerless raw file, beside
# umbra render with one thread (and, for lightvolume, with --simd scalar: a
# brick render is scalar code only). Two volumes, 512x512 images:
#  - B1's volume (256^3 uint8, umbra_bench --dump) with --shadows none and
#    lightvolume, mpirun -np 1, 2 and (oversubscribed on two cores) 4 and 8,
#    the median of RUNS runs each;
#  - a 512^3 uint16 volume: B1's field upsampled 2x (nearest, value x 257,
#    so B1's TF scaled by 257 shows the same scene) with --shadows none and
#    lightvolume at --light-grid-scale 0.5, -np 1, 2, 4 and 8, RUNS512 runs
#    each (default 1). RUNS512=0 skips it.
# Per run, from --stats: the slowest rank's load, render and composite
# times, the total, IceT's bytes sent summed over the ranks and the largest
# peak RSS; for lightvolume also the slowest rank's light sweep, the longest
# wait in it for the ranks nearer the light (MPI_Recv) and the sweep's bytes
# sent summed over the ranks. wall: the whole command's wall time (for
# umbra render it adds the load; for mpirun, MPI's start-up and shut-down).
#
# usage: bench/mpi_scaling.sh [BUILD_DIR] [RUNS] [RUNS512]   (default build-mpi, 3, 1)
set -eu
export HWLOC_COMPONENTS=-gl     # see tests/mpi/run_compare.sh
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-"$(dirname "$here")/build-mpi"}
runs=${2:-3}
runs512=${3:-1}
[ -x "$build/umbra-mpi" ] || { echo "no $build/umbra-mpi: configure with -DUMBRA_MPI=ON (scripts/setup-mpi.sh)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$build/bench/umbra_bench" --dump "$tmp" >/dev/null
n=$(python3 -c "import os; print(round(os.path.getsize('$tmp/b1.raw') ** (1/3)))")
view="--size 512x512 --threads 1 --view 30,20 --quiet"
# wall COMMAND...: the command's wall time in ms, a space, then its output
cat >"$tmp/wall.py" <<'PY'
import subprocess, sys, time
t = time.perf_counter()
out = subprocess.run(sys.argv[1:], stdout=subprocess.PIPE, check=True).stdout
sys.stdout.write("%.1f %s" % ((time.perf_counter() - t) * 1000, out.decode()))
PY
wall="python3 $tmp/wall.py"

single() {   # RUNS FILE LABEL OPTIONS...
  nr=$1 file=$2 label=$3; shift 3
  for r in $(seq "$nr"); do
    $wall "$build/umbra" render "$file" "$@" -o "$tmp/s.png" --stats |
      python3 -c "
import json, sys
w, s = sys.stdin.read().split(' ', 1)
d = json.loads(s)
print(d['ms_total'], d['ms_light'], d['peak_rss_mib'], w)"
  done | python3 -c "
import sys, statistics
rows = [[float(v) for v in l.split()] for l in sys.stdin]
print('%-17s total %8.1f ms  light %7.1f                                      peak %6.1f MiB  wall %7.1f ms' %
      ('$label', statistics.median(r[0] for r in rows), statistics.median(r[1] for r in rows), max(r[2] for r in rows),
       statistics.median(r[3] for r in rows)))"
}

distributed() {   # RUNS NP FILE SHADOWS OPTIONS...
  nr=$1 np=$2 file=$3 shadows=$4; shift 4
  for r in $(seq "$nr"); do
    $wall mpirun --oversubscribe --allow-run-as-root -np "$np" "$build/umbra-mpi" render "$file" "$@" \
      --shadows "$shadows" -o "$tmp/m.png" --stats | python3 -c "
import json, sys
w, s = sys.stdin.read().split(' ', 1)
d = [json.loads(l) for l in s.splitlines() if l.strip()]
print(max(x['ms_load'] for x in d), max(x['ms_render'] for x in d), max(x['ms_composite'] for x in d),
      max(x['ms_total'] for x in d), sum(x['icet_bytes_sent'] for x in d), max(x['peak_rss_mib'] for x in d),
      max(x['ms_light'] for x in d), max(x['ms_light_wait'] for x in d), sum(x['light_bytes_sent'] for x in d), w)"
  done | python3 -c "
import sys, statistics
rows = [[float(v) for v in l.split()] for l in sys.stdin]
m = [statistics.median(r[i] for r in rows) for i in range(10)]
line = ('umbra-mpi -np %-3s total %8.1f ms  load %6.1f  render %7.1f  composite %6.1f  IceT %7.2f MiB  peak %6.1f MiB  wall %7.1f ms'
        % ('$np', m[3], m[0], m[1], m[2], m[4] / 2**20, max(r[5] for r in rows), m[9]))
if '$shadows' == 'lightvolume':
    line += '  light %7.1f  wait %7.1f  sent %6.2f MiB' % (m[6], m[7], m[8] / 2**20)
print(line)"
}

# One volume: its single-process rows and its distributed rows.
scene() {   # RUNS TITLE FILE NP_LIST LIGHT_OPTIONS -- OPTIONS...
  nr=$1 title=$2 file=$3 nps=$4 lvopts=$5; shift 6
  for shadows in none lightvolume; do
    extra=""
    [ "$shadows" = lightvolume ] && extra=$lvopts
    echo "$title, --shadows $shadows${extra:+ $extra}, 512x512, one thread a rank; median of $nr"
    single "$nr" "$file" "umbra render" "$@" --shadows $shadows $extra
    [ "$shadows" = lightvolume ] && single "$nr" "$file" "  --simd scalar" "$@" --shadows $shadows $extra --simd scalar
    for np in $nps; do
      distributed "$nr" "$np" "$file" "$shadows" "$@" $extra
    done
  done
}

scene "$runs" "B1 ${n}^3 uint8" "$tmp/b1.raw" "1 2 4 8" "" -- \
  --raw $n,$n,$n,uint8 --tf "$tmp/b1_tf.json" $view

[ "$runs512" -gt 0 ] || exit 0
# B1 at 2n^3 uint16: each voxel 2x2x2, value v*257 (uint16 little-endian
# bytes v,v), so the scene is B1's, 256 MiB on disk; the TF's x scaled to match.
m=$((2 * n))
python3 - "$tmp" "$n" <<'PY'
import json, sys
tmp, n = sys.argv[1], int(sys.argv[2])
with open(tmp + "/b1.raw", "rb") as f, open(tmp + "/b5.raw", "wb") as out:
    for z in range(n):
        s = f.read(n * n)
        x = bytearray(4 * n * n)            # each voxel: 2 in x, 2 bytes each
        for k in range(4):
            x[k::4] = s
        r = 4 * n
        sl = b"".join(bytes(x[i * r:(i + 1) * r]) * 2 for i in range(n))   # 2 in y
        out.write(sl)
        out.write(sl)                       # 2 in z
tf = json.load(open(tmp + "/b1_tf.json"))
for m in tf:
    for key, w in (("RGBPoints", 4), ("Points", 4)):
        p = m[key]
        for i in range(0, len(p), w):
            p[i] *= 257
json.dump(tf, open(tmp + "/b5_tf.json", "w"))
PY
scene "$runs512" "${m}^3 uint16 (B1 upsampled)" "$tmp/b5.raw" "1 2 4 8" "--light-grid-scale 0.5" -- \
  --raw $m,$m,$m,uint16 --tf "$tmp/b5_tf.json" $view
