#!/bin/sh
# channel_cost.sh -- the time cost of --channel: the carotid of
# ../shared/data (76x49x45 velocity vectors) with its x component alone
# (one channel) and with its y component as a second channel, same view,
# 512x512, medians of RUNS renders per row (ms_render of `umbra render
# --stats`), per shadow method. Two channels run the scalar code (channels
# route there, as labels do), so one channel is also timed with
# --simd scalar to separate the second channel's own cost.
#   bench/channel_cost.sh [UMBRA [RUNS [THREADS]]]
UMBRA=${1:-build-channels/umbra}
RUNS=${2:-5}
THREADS=${3:-2}
HERE=$(cd "$(dirname "$0")" && pwd)
DATA=${UMBRA_SHARED_DATA:-$HERE/../../shared/data}/carotid/carotid.vtk
TF=$HERE/../docs/gallery/tf
OUT=${TMPDIR:-/tmp}/channel_cost.$$.png
trap 'rm -f "$OUT"' EXIT
. "$(cd "$(dirname "$0")" && pwd)/lib.sh"     # median, field
printf '%-12s %-14s %10s %12s %8s\n' shadows case render_ms samples ratio
for shadows in none raymarch lightvolume halfangle; do
  base=""
  for row in one one-scalar two; do
    case $row in
      one) c="--channel 0:$TF/velocity-red.json" ;;
      one-scalar) c="--channel 0:$TF/velocity-red.json --simd scalar" ;;
      two) c="--channel 0:$TF/velocity-red.json --channel 1:$TF/velocity-green.json" ;;
    esac
    stats=""
    i=0
    while [ $i -lt "$RUNS" ]; do
      stats="$stats$("$UMBRA" render "$DATA" $c --view 30,20 --shadows $shadows \
                    --threads "$THREADS" -o "$OUT" --stats --quiet)
"
      i=$((i + 1))
    done
    r=$(printf '%s' "$stats" | field ms_render | median)
    n=$(printf '%s' "$stats" | field samples | tail -1)
    [ -z "$base" ] && base=$r
    printf '%-12s %-14s %10s %12s %8s\n' $shadows $row "$r" "$n" "$(awk -v a="$r" -v b="$base" 'BEGIN { printf "%.2f", a / b }')"
  done
done
