#!/bin/sh
# clip_cost.sh -- the time cost of --clip and --crop (issue #23) over the
# same visible volume: the aorta CT of ../shared/data with CT-AAA,
# 512x512, medians of RUNS renders per row (ms_render of `umbra render
# --stats`). The crop box and the six planes enclose the whole volume, so
# the image is the same and the difference is the clipping's own cost; the
# last rows show a half crop and a half-space cut (less to march).
#   bench/clip_cost.sh [UMBRA [RUNS [THREADS]]]
UMBRA=${1:-build-clip/umbra}
RUNS=${2:-5}
THREADS=${3:-2}
DATA=${UMBRA_SHARED_DATA:-$(dirname "$0")/../../shared/data}/totalseg_aorta_ct/ct_cropped.nii.gz
OUT=${TMPDIR:-/tmp}/clip_cost.$$.png
trap 'rm -f "$OUT"' EXIT
median() { sort -n | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
field() { sed -n "s/.*\"$1\":\([0-9.e+-]*\).*/\1/p"; }
six="--clip 1,0,0,1e5 --clip -1,0,0,1e5 --clip 0,1,0,1e5 --clip 0,-1,0,1e5 --clip 0,0,1,1e5 --clip 0,0,-1,1e5"
printf '%-12s %-22s %10s %12s\n' shadows clipping render_ms samples
for shadows in none raymarch halfangle lightvolume; do
  for row in none crop-index-all crop-world-all six-planes crop-index-half clip-half; do
    case $row in
      none) c="" ;;
      crop-index-all) c="--crop-index -1,1000,-1,1000,-1,1000" ;;
      crop-world-all) c="--crop -1e5,1e5,-1e5,1e5,-1e5,1e5" ;;
      six-planes) c="$six" ;;
      crop-index-half) c="--crop-index -1,60,-1,1000,-1,1000" ;;
      clip-half) c="--clip 1,1,0,0" ;;
    esac
    stats=""
    i=0
    while [ $i -lt "$RUNS" ]; do
      stats="$stats$("$UMBRA" render "$DATA" --tf CT-AAA --shadows $shadows $c --threads "$THREADS" -o "$OUT" --stats)
"
      i=$((i + 1))
    done
    r=$(printf '%s' "$stats" | field ms_render | median)
    n=$(printf '%s' "$stats" | field samples | tail -1)
    printf '%-12s %-22s %10s %12s\n' $shadows $row "$r" "$n"
  done
done
