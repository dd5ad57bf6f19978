#!/bin/sh
# test_gz_memory.sh UMBRA_MPI DIR
#
# A 384^3 uint16 gzip NRRD (108 MiB of voxels, make_gz_case.py) under
# mpirun -np 4: every rank inflates its brick as a stream (read_whole
# false in --stats) and no rank's peak RSS reaches the volume's bytes
# (read whole, each rank would hold all of them).
set -eu
export HWLOC_COMPONENTS=-gl     # see run_compare.sh
umbra_mpi=$1; dir=$2
here=$(dirname "$0")
n=384
[ -f "$dir/big.nrrd" ] || python3 "$here/make_gz_case.py" synthetic $n "$dir" big
mpirun --oversubscribe --allow-run-as-root -np 4 "$umbra_mpi" render "$dir/big.nrrd" -o "$dir/big.png" \
    --size 160x160 --threads 1 --view 30,20 --stats > "$dir/big-stats.json"
exec python3 - "$dir/big-stats.json" $n <<'PY'
import json, sys
ranks = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
n = int(sys.argv[2])
whole = n ** 3 * 2 / 2 ** 20
peak = max(r["peak_rss_mib"] for r in ranks)
streamed = sum(not r["read_whole"] for r in ranks)
print("4 ranks: %d streamed their brick; largest peak RSS %.1f MiB, the volume %.1f MiB" % (streamed, peak, whole))
sys.exit(0 if len(ranks) == 4 and streamed == 4 and peak < whole else 1)
PY
