#!/bin/sh
# light_table.sh -- the light volume's error and time table: for B1's
# blobs over the floor (256^3) and the aorta CT (../shared/data, ct-skin
# and ct-bone), every shadow method and light-grid scale (1, 0.5, 0.25):
# relative RMSE against raymarch at the same options, and the frame time
# with the grid rebuilt every frame (the default light, which turns with
# the camera), against --shadows none, from interleaved rounds.
#
# usage: bench/light_table.sh [REPEATS] [umbra_bench options]
#
#   bench/light_table.sh                 3 repeats, 512x512, 2 threads, 5 runs
#   bench/light_table.sh 1 --runs 2      one quick pass
#   bench/light_table.sh 3 --size 256x256 --png /tmp/lv
#
# Each repeat is one `umbra_bench --scenes LV` (scene LV, bench/README.md);
# the errors are the same every time, the times move with the machine: quote
# the medians of the repeats' "x none" ratios. Builds like run.sh (BUILD_DIR,
# JOBS). The ray-marched references take about 10 s each on 2 cores.
set -eu

here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
build=${BUILD_DIR:-"$root/build-bench"}
jobs=${JOBS:-2}
repeats=3
case "${1:-}" in [0-9]*) repeats=$1; shift ;; esac

cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j"$jobs" --target umbra_bench >/dev/null
threads=$(nproc 2>/dev/null || echo 2)
[ "$threads" -gt 2 ] && threads=2
i=1
while [ "$i" -le "$repeats" ]; do
    echo "## repeat $i of $repeats ($(date -u +%H:%M:%S) UTC, load $(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null || echo ?))"
    "$build/bench/umbra_bench" --scenes LV --threads "$threads" "$@" | grep '^#'
    i=$((i + 1))
done
