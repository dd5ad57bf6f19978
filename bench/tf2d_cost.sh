#!/bin/sh
# tf2d_cost.sh -- the time cost of --tf2d: the engine of ../shared/data
# (256x256x128 uint8) with the gallery's 1D TF, then with the gallery's 2D
# TF (docs/gallery/tf/engine-tf2d.json), on the gallery's view, 512x512,
# medians of RUNS renders per row (ms_render of `umbra render --stats`),
# per shadow method. A 2D TF runs the scalar code (as gradient opacity
# does), so the 1D TF is also timed with --simd scalar; the two TFs show
# different samples, so compare the time per sample too (ns_per_sample:
# render time over view and light samples).
#   bench/tf2d_cost.sh [UMBRA [RUNS [THREADS]]]
UMBRA=${1:-build-tf2d/umbra}
RUNS=${2:-5}
THREADS=${3:-2}
HERE=$(dirname "$0")
DATA=${UMBRA_SHARED_DATA:-$HERE/../../shared/data}/engine/engine.vti
TF=$HERE/../docs/gallery/tf
OUT=${TMPDIR:-/tmp}/tf2d_cost.$$.png
trap 'rm -f "$OUT"' EXIT
. "$(cd "$(dirname "$0")" && pwd)/lib.sh"     # median, field
printf '%-12s %-10s %10s %12s %12s %8s %14s\n' shadows case render_ms samples light_samp ratio ns_per_sample
for shadows in none lightvolume halfangle; do
  base=""
  for row in 1d 1d-scalar tf2d; do
    case $row in
      1d) c="" ;;
      1d-scalar) c="--simd scalar" ;;
      tf2d) c="--tf2d $TF/engine-tf2d.json" ;;
    esac
    stats=""
    i=0
    while [ $i -lt "$RUNS" ]; do
      stats="$stats$("$UMBRA" render "$DATA" --tf "$TF/engine.json" --view 30,25 --light-azimuth 30 --size 512x512 \
                    --shadows $shadows $c --threads "$THREADS" -o "$OUT" --stats --quiet)
"
      i=$((i + 1))
    done
    r=$(printf '%s' "$stats" | field ms_render | median)
    n=$(printf '%s' "$stats" | field samples | tail -1)
    l=$(printf '%s' "$stats" | field light_samples | tail -1)
    [ -z "$base" ] && base=$r
    printf '%-12s %-10s %10s %12s %12s %8s %14s\n' $shadows $row "$r" "$n" "$l" \
      "$(awk -v a="$r" -v b="$base" 'BEGIN { printf "%.2f", a / b }')" \
      "$(awk -v a="$r" -v n="$n" -v l="$l" -v t="$THREADS" 'BEGIN { printf "%.0f", a * 1e6 * t / (n + l) }')"
  done
done
