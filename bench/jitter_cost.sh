#!/bin/sh
# jitter_cost.sh -- the time cost of jittered ray starts and of
# pre-integrated classification against post-classification (issue #22):
# the aorta CT of ../shared/data with Slicer's CT-AAA, shadows none and
# lightvolume and halfangle, 512x512, medians of RUNS renders per row (ms_render and
# ms_setup of `umbra render --stats`; ms_setup holds the tables' build).
#   bench/jitter_cost.sh [UMBRA [RUNS [THREADS]]]
UMBRA=${1:-build-jitter/umbra}
RUNS=${2:-5}
THREADS=${3:-2}
DATA=${UMBRA_SHARED_DATA:-$(dirname "$0")/../../shared/data}/totalseg_aorta_ct/ct_cropped.nii.gz
OUT=${TMPDIR:-/tmp}/jitter_cost.$$.png
trap 'rm -f "$OUT" "$OUT.rows"' EXIT
. "$(cd "$(dirname "$0")" && pwd)/lib.sh"     # median, field
printf '%-12s %-5s %-14s %-6s %10s %10s %12s\n' shadows step classify jitter render_ms setup_ms samples
for shadows in none lightvolume halfangle; do
  rows='0.5 post off|0.5 post on|0.5 preintegrated off|0.5 preintegrated on|1 post on|1 preintegrated on'
  printf '%s\n' "$rows" | tr '|' '\n' > "$OUT.rows"
  while read -r row; do
    set -- $row
    stats=""
    i=0
    while [ $i -lt "$RUNS" ]; do
      stats="$stats$("$UMBRA" render "$DATA" --tf CT-AAA --shadows $shadows --step $1 --classify $2 --jitter $3 \
                    --threads "$THREADS" -o "$OUT" --stats </dev/null)
"
      i=$((i + 1))
    done
    r=$(printf '%s' "$stats" | field ms_render | median)
    s=$(printf '%s' "$stats" | field ms_setup | median)
    n=$(printf '%s' "$stats" | field samples | tail -1)
    printf '%-12s %-5s %-14s %-6s %10s %10s %12s\n' $shadows $1 $2 $3 "$r" "$s" "$n"
  done < "$OUT.rows"
done
