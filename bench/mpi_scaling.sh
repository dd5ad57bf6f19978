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
# Memory (MEMORY=1, the default): each volume's per-rank peak RSS at -np 4
# with --shadows none, read from the headerless raw file (each rank reads
# its brick's rows) and from a gzip NRRD of the same voxels (each rank
# inflates the stream up to its brick's end, keeping only the brick:
# src/io/inflate_box.c), beside the runtime's own floor (the same command
# on a 2^3 volume: MPI, IceT and the image buffers). RUNS=0 skips B1's
# scaling rows, RUNS512=0 the 512^3 ones (not its memory rows).
#
# usage: bench/mpi_scaling.sh [BUILD_DIR] [RUNS] [RUNS512] [MEMORY]   (default build-mpi, 3, 1, 1)
set -eu
export HWLOC_COMPONENTS=-gl     # see tests/mpi/run_compare.sh
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-"$(dirname "$here")/build-mpi"}
runs=${2:-3}
runs512=${3:-1}
memory=${4:-1}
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

# One -np 4 run's slowest load, largest peak RSS and whether any rank
# read the whole file.
memrow() {   # LABEL FILE OPTIONS...
  label=$1 file=$2; shift 2
  mpirun --oversubscribe --allow-run-as-root -np 4 "$build/umbra-mpi" render "$file" "$@" --shadows none \
    -o "$tmp/m.png" --stats | python3 -c "
import json, sys
d = [json.loads(l) for l in sys.stdin if l.strip()]
print('%-26s -np 4  load %7.1f ms  peak %6.1f MiB  %s' % ('$label', max(x['ms_load'] for x in d),
      max(x['peak_rss_mib'] for x in d), 'read whole' if any(x['read_whole'] for x in d) else 'bricks only'))"
}

# A gzip NRRD of a headerless raw file (dims, type), level 1, written as a
# stream: OUT.nrrd (attached), and OUT2.nhdr over OUT2.gz, the same stream
# after one line that "line skip: 1" passes over (such data is read
# whole: what every compressed brick cost before it was streamed).
gzip_nrrd() {   # RAW OUT N TYPE
  python3 - "$@" <<'PY'
import gzip, os, shutil, sys
raw, out, n, t = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
head = "NRRD0004\ntype: %s\ndimension: 3\nsizes: %d %d %d\nencoding: gzip\nendian: little\n" % (
    {"uint8": "uchar", "uint16": "ushort"}[t], n, n, n)
with open(raw, "rb") as f, open(out + ".nrrd", "wb") as o:
    o.write((head + "\n").encode())
    at = o.tell()
    with gzip.GzipFile(fileobj=o, mode="wb", compresslevel=1) as g:
        shutil.copyfileobj(f, g, 1 << 22)
with open(out + ".nrrd", "rb") as f, open(out + "2.gz", "wb") as o:
    o.write(b"a line to skip\n")
    f.seek(at)
    shutil.copyfileobj(f, o, 1 << 22)
with open(out + "2.nhdr", "w") as h:
    h.write(head + "line skip: 1\ndata file: %s2.gz\n" % os.path.basename(out))
PY
}

memory_rows() {   # TITLE RAW N TYPE TF
  title=$1 raw=$2 nn=$3 t=$4 tf=$5
  gzip_nrrd "$raw" "$tmp/gz" "$nn" "$t"
  echo "$title: per-rank peak at -np 4, --shadows none, 512x512 (volume $(python3 -c "print('%.0f' % (${nn}**3 * ${t#uint} / 8 / 2**20))") MiB; gzip NRRD $(($(stat -c %s "$tmp/gz.nrrd") / 1048576)) MiB)"
  memrow "raw (rows of the brick)" "$raw" --raw $nn,$nn,$nn,$t --tf "$tf" $view
  memrow "gzip NRRD (streamed)" "$tmp/gz.nrrd" --tf "$tf" $view
  memrow "gzip, line skip (whole)" "$tmp/gz2.nhdr" --tf "$tf" $view
  rm -f "$tmp"/gz*
}

if [ "$runs" -gt 0 ]; then
scene "$runs" "B1 ${n}^3 uint8" "$tmp/b1.raw" "1 2 4 8" "" -- \
  --raw $n,$n,$n,uint8 --tf "$tmp/b1_tf.json" $view
fi
if [ "$memory" -gt 0 ]; then
  python3 -c "open('$tmp/floor.raw', 'wb').write(bytes(range(0, 256, 32)))"
  echo "floor: the same command on a 2^3 volume"
  memrow "2^3 raw" "$tmp/floor.raw" --raw 2,2,2,uint8 $view
  memrow "2^3 raw, 16x16 image" "$tmp/floor.raw" --raw 2,2,2,uint8 $view --size 16x16
  memory_rows "B1 ${n}^3 uint8" "$tmp/b1.raw" "$n" uint8 "$tmp/b1_tf.json"
fi

[ "$runs512" -gt 0 ] || [ "$memory" -gt 0 ] || exit 0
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
if [ "$runs512" -gt 0 ]; then
scene "$runs512" "${m}^3 uint16 (B1 upsampled)" "$tmp/b5.raw" "1 2 4 8" "--light-grid-scale 0.5" -- \
  --raw $m,$m,$m,uint16 --tf "$tmp/b5_tf.json" $view
fi
[ "$memory" -gt 0 ] && memory_rows "${m}^3 uint16 (B1 upsampled)" "$tmp/b5.raw" "$m" uint16 "$tmp/b5_tf.json"
exit 0
