#!/bin/sh
# label_cost.sh -- the time cost of --labels: the abdominal CT of
# ../shared/data (TotalSegmentator's example, 122x101x30) with CT-bone,
# alone and with its segmentation overlaid, on the same view, 512x512,
# medians of RUNS renders per row (ms_render of `umbra render --stats`),
# per shadow method. The CT alone and the overlay are also timed with
# --simd scalar (the vector code's share beside the labels' own cost).
#   bench/label_cost.sh [UMBRA [RUNS [THREADS]]]
UMBRA=${1:-build-labels/umbra}
RUNS=${2:-5}
THREADS=${3:-2}
DATA=${UMBRA_SHARED_DATA:-$(dirname "$0")/../../shared/data}/totalseg_example
OUT=${TMPDIR:-/tmp}/label_cost.$$.png
trap 'rm -f "$OUT"' EXIT
. "$(cd "$(dirname "$0")" && pwd)/lib.sh"     # median, field
printf '%-12s %-14s %10s %12s %8s\n' shadows case render_ms samples ratio
for shadows in none raymarch lightvolume halfangle; do
  base=""
  for row in ct ct-scalar overlay overlay-scalar; do
    case $row in
      ct) c="" ;;
      ct-scalar) c="--simd scalar" ;;
      overlay) c="--labels $DATA/example_seg.nii.gz" ;;
      overlay-scalar) c="--labels $DATA/example_seg.nii.gz --simd scalar" ;;
    esac
    stats=""
    i=0
    while [ $i -lt "$RUNS" ]; do
      stats="$stats$("$UMBRA" render "$DATA/example_ct_sm.nii.gz" --tf ct-bone --view anterior --shadows $shadows $c \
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
