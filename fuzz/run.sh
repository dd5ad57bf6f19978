#!/bin/sh
# run.sh BUILD TARGET [SECONDS] -- run one libFuzzer target of a
# -DUMBRA_FUZZ=ON build (see README.md) on one core: new inputs go to
# BUILD/fuzz/work/TARGET/corpus, crashes to BUILD/fuzz/work/TARGET/artifacts,
# libFuzzer's log to BUILD/fuzz/work/TARGET/fuzz-0.log; the summary (exec/s,
# cov, ft, crashes) is printed at the end. FUZZ_TIMEOUT: seconds before an
# input counts as a hang (default 10; DICOM needs more, see README.md).
set -eu
src=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "$1" && pwd)
t=$2
secs=${3:-600}
bin=$build/fuzz/fuzz_$t
work=$build/fuzz/work/$t
[ -x "$bin" ] || { echo "run.sh: no $bin (configure with -DUMBRA_FUZZ=ON, CC=clang-14)" >&2; exit 2; }
mkdir -p "$work/corpus" "$work/artifacts"
dirs="$work/corpus $build/fuzz/corpus/$t"
[ -d "$src/fuzz/regressions/$t" ] && dirs="$dirs $src/fuzz/regressions/$t"
extra=""
# A GDCM assertion is escaped from with longjmp (see fuzz_dicom.cpp), which
# leaks; GDCM's allocations are bounded by the reader's memory budget (1 GiB
# for these small inputs), and a few of them together may pass 2 GB of RSS.
[ "$t" = dicom ] && extra="-detect_leaks=0 -rss_limit_mb=${FUZZ_RSS:-4096} -malloc_limit_mb=${FUZZ_RSS:-4096}"
# Teem leaks its bzip2 reader (megabytes) on every corrupt stream (see
# lsan.supp): over ten minutes that passes libFuzzer's default 2 GB.
[ "$t" = nrrd ] && extra="-rss_limit_mb=${FUZZ_RSS:-8192} -malloc_limit_mb=2048"
cd "$work"
rm -f fuzz-0.log
export LSAN_OPTIONS="suppressions=$src/fuzz/lsan.supp:print_suppressions=0"
# shellcheck disable=SC2086
"$bin" -max_total_time="$secs" -workers=1 -jobs=1 -print_final_stats=1 -timeout="${FUZZ_TIMEOUT:-10}" \
  -dict="$src/fuzz/$t.dict" -artifact_prefix="$work/artifacts/" $extra $dirs >/dev/null 2>&1 || true
log=$work/fuzz-0.log
echo "== $t ($secs s)"
grep -E "INITED|DONE" "$log" | tail -2 || true
grep -E "^stat::|^Done" "$log" || true
grep -E "^==[0-9]+==ERROR|^SUMMARY|deadly signal|^==[0-9]+== ERROR: libFuzzer|runtime error" "$log" | head -5 || true
ls "$work/artifacts" 2>/dev/null | sed 's/^/artifact: /' || true
