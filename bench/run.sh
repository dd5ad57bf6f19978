#!/bin/sh
# run.sh -- build umbra's benchmark suite in Release mode and run it.
#
# usage: bench/run.sh [umbra_bench options]
#
#   bench/run.sh                        all scenes, 512x512, 5 timed runs each
#   bench/run.sh --quick                smoke test: 128^3 volumes, 256x256, 3 runs
#   bench/run.sh --scenes B1,B2 --runs 9
#   bench/run.sh --size 1024x1024 --threads 1,2,4
#   bench/run.sh --png /tmp/bench-images   also keep the last image of each row
#
# Every argument is passed to umbra_bench unchanged (umbra_bench --help lists
# them). The build goes to build-bench/ beside this folder's parent (the
# checkout root), configured with CMAKE_BUILD_TYPE=Release; set BUILD_DIR to
# use another folder and JOBS for the parallel build (default 2).
# The machine is shared: compare ratios within one run and quote medians.
set -eu

here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
build=${BUILD_DIR:-"$root/build-bench"}
jobs=${JOBS:-2}

cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j"$jobs" --target umbra_bench >/dev/null
exec "$build/bench/umbra_bench" "$@"
