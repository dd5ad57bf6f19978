#!/bin/sh
# run.sh BUILD TARGET [SECONDS] -- run one libFuzzer target of a
# -DUMBRA_FUZZ=ON build (see README.md) on one core: new inputs go to
# BUILD/fuzz/runs/TARGET/corpus, crashes to BUILD/fuzz/runs/TARGET/artifacts,
# libFuzzer's log to BUILD/fuzz/runs/TARGET/fuzz-0.log; the summary (exec/s,
# cov, ft, crashes) is printed at the end. FUZZ_TIMEOUT: seconds before an
# input counts as a hang (default 10; DICOM needs more, see README.md).
set -eu
src=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "$1" && pwd)
t=$2
secs=${3:-600}
bin=$build/fuzz/fuzz_$t
work=$build/fuzz/runs/$t
[ -x "$bin" ] || { echo "run.sh: no $bin (configure with -DUMBRA_FUZZ=ON, CC=clang-14)" >&2; exit 2; }
mkdir -p "$work/corpus" "$work/artifacts"
dirs="$work/corpus $build/fuzz/corpus/$t"
[ -d "$src/fuzz/regressions/$t" ] && dirs="$dirs $src/fuzz/regressions/$t"
extra=""
# A GDCM assertion is escaped from with longjmp (see fuzz_dicom.cpp), which
# leaks GDCM's objects (~0.5 MB an escape: gigabytes within minutes), so the
# DICOM target runs in libFuzzer's fork mode: jobs in child processes, one
# that runs out of memory is replaced (GDCM's allocations themselves are
# bounded by the budget in fuzz_dicom.cpp, so those are the leaks).
if [ "$t" = dicom ]; then
  extra="-fork=1 -ignore_ooms=1 -detect_leaks=0 -rss_limit_mb=4096 -malloc_limit_mb=1024"
  export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
fi
# Teem leaks its bzip2 reader (megabytes) on every corrupt stream (see
# lsan.supp): over ten minutes that passes libFuzzer's default 2 GB.
[ "$t" = nrrd ] && extra="-rss_limit_mb=${FUZZ_RSS:-8192} -malloc_limit_mb=2048"
# Text headers break on long lines (a 5,000-character file name, a
# kilobyte value), which libFuzzer's default -max_len of 4096, grown slowly
# from small seeds, never reaches: the text targets get 64 kB at once
# (-len_control=0), and the long seeds of make_corpus.py stay whole.
# FUZZ_MAX_LEN overrides it.
case $t in
  nrrd|mhd|vtk|vvd|dat|vti|tf|scene|cli) extra="$extra -max_len=${FUZZ_MAX_LEN:-65536} -len_control=0" ;;
esac
cd "$work"
rm -f fuzz-0.log
export LSAN_OPTIONS="suppressions=$src/fuzz/lsan.supp:print_suppressions=0"
# shellcheck disable=SC2086
"$bin" -max_total_time="$secs" -workers=1 -jobs=1 -print_final_stats=1 -timeout="${FUZZ_TIMEOUT:-10}" \
  -dict="$src/fuzz/$t.dict" -artifact_prefix="$work/artifacts/" $extra $dirs >/dev/null 2>&1 || true
log=$work/fuzz-0.log
echo "== $t ($secs s)"
grep -E "INITED|DONE" "$log" | tail -2 || true
grep -E "^#[0-9]+: cov:" "$log" | tail -1 || true      # fork mode (dicom)
grep -E "^stat::|^Done" "$log" || true
# The longest input it kept (libFuzzer's -max_len is a bound, not a size).
big=$(find "$work/corpus" -type f -printf '%s\n' 2>/dev/null | sort -n | tail -1)
echo "longest kept input: ${big:-0} bytes"
grep -E "^==[0-9]+==ERROR|^SUMMARY|deadly signal|^==[0-9]+== ERROR: libFuzzer|runtime error" "$log" | head -5 || true
ls "$work/artifacts" 2>/dev/null | sed 's/^/artifact: /' || true
