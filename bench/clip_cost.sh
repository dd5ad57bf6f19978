#!/bin/sh
# clip_cost.sh -- the time cost of --clip and --crop (issue #23): the aorta
# CT of ../shared/data with CT-AAA, 512x512, every shadow method, the
# median ms_render of RUNS interleaved rounds per row and its ratio to no
# clipping in the same rounds (`umbra render --stats`).
#
# Rows:
#   none        no clipping
#   air-cut     one plane through air only: it cuts the box's corner
#               (+x, +y, +z) 24 mm deep, where CT-AAA shows nothing, so the
#               image is the same (checked: "same" in the last column) but
#               the plane is live (no plane that keeps the whole box is
#               dropped at set-up; this one is not)
#   air-cut-3   three such planes at three corners (+x +y -z and -x +y +z
#               12 mm deep)
#   matter-cut  one plane through matter: x <= 18.34 mm (the volume's
#               middle, index 60) removes half of it
#   crop-half   the same half as an index crop (--crop-index -1,60,...)
# The air cuts measure what a live plane costs over the same image; the
# matter cut renders less, so its row also gives ms per million samples
# (view and light samples) against no clipping's.
#   bench/clip_cost.sh [UMBRA [RUNS [THREADS]]]
UMBRA=${1:-build/umbra}
RUNS=${2:-5}
THREADS=${3:-2}
DATA=${UMBRA_SHARED_DATA:-$(dirname "$0")/../../shared/data}/totalseg_aorta_ct/ct_cropped.nii.gz
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
. "$(cd "$(dirname "$0")" && pwd)/lib.sh"     # median, field
# the world box: x -71.66 .. 106.84, y -255.66 .. -68.16, z 540.2 .. 784.7 (mm)
air1="--clip 1,1,1,799.38"
air3="$air1 --clip 1,1,-1,-513.52 --clip -1,1,1,776.2"
rows="none air-cut air-cut-3 matter-cut crop-half"
args() {
  case $1 in
    none) echo "" ;;
    air-cut) echo "$air1" ;;
    air-cut-3) echo "$air3" ;;
    matter-cut) echo "--clip 1,0,0,18.34" ;;
    crop-half) echo "--crop-index -1,60,-1,1000,-1,1000" ;;
  esac
}
printf '%-12s %-11s %9s %7s %12s %12s %8s %s\n' shadows clipping render_ms "x none" samples light ms/Msmp image
for shadows in none raymarch halfangle lightvolume; do
  r=0
  while [ $r -lt "$RUNS" ]; do
    for row in $rows; do
      "$UMBRA" render "$DATA" --tf CT-AAA --shadows $shadows $(args $row) --threads "$THREADS" \
        -o "$TMP/$shadows-$row.pfm" --quiet --stats > "$TMP/stats"
      echo "$row $(field ms_render < "$TMP/stats") $(field samples < "$TMP/stats") $(field light_samples < "$TMP/stats")"
    done
    r=$((r + 1))
  done > "$TMP/times"
  for row in $rows; do
    if [ "$row" = none ]; then same="-"
    elif cmp -s "$TMP/$shadows-none.pfm" "$TMP/$shadows-$row.pfm"; then same=same
    else same=differs; fi
    echo "$row $same"
  done > "$TMP/same"
  python3 - "$shadows" "$TMP/times" "$TMP/same" <<'EOF'
import statistics, sys
shadows, times, same = sys.argv[1], sys.argv[2], sys.argv[3]
rounds, t, smp = {}, {}, {}
order = []
for line in open(times):
    row, ms, s, l = line.split()
    if row not in t: order.append(row)
    t.setdefault(row, []).append(float(ms))
    smp[row] = (int(float(s)), int(float(l)))
img = dict(line.split() for line in open(same))
base = t['none']
for row in order:
    ratio = statistics.median(a / b for a, b in zip(t[row], base))
    ms = statistics.median(t[row])
    s, l = smp[row]
    per = ms / ((s + l) / 1e6)
    print('%-12s %-11s %9.1f %7.3f %12d %12d %8.2f %s' % (shadows, row, ms, ratio, s, l, per, img[row]))
EOF
done
