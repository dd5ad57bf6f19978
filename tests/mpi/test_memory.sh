#!/bin/sh
# test_memory.sh UMBRA UMBRA_MPI DIR
#
# Each rank holds its brick, not the volume: a 256^3 uint16 raw file (32
# MiB) rendered by 4 ranks, each reading only its rows. What a rank holds
# above the runtime's own floor (MPI and IceT's libraries, about 18 MiB
# resident, measured on a 3^3 volume with the same image) is at most 0.35
# of what umbra render holds above its floor (measured alike). The absolute
# peaks are printed too: the floor alone is some 0.4 of the single
# process's peak at this size (docs/SCALING.md).
set -eu
export HWLOC_COMPONENTS=-gl
umbra=$1; umbra_mpi=$2; dir=$3
mkdir -p "$dir"
trap 'rm -f "$dir/big.raw" "$dir/tiny.raw"' EXIT
head -c 33554432 /dev/urandom > "$dir/big.raw"
head -c 54 /dev/urandom > "$dir/tiny.raw"
opts="--size 160x160 --threads 1 --view 30,20 --stats"
peak() {   # the largest peak_rss_mib of the --stats lines on stdin
    grep -o '"peak_rss_mib":[0-9.]*' | cut -d: -f2 | sort -g | tail -1
}
mpi="mpirun --oversubscribe --allow-run-as-root -np 4"
S=$("$umbra" render "$dir/big.raw" --raw 256,256,256,uint16 -o "$dir/s.pfm" $opts | peak)
s0=$("$umbra" render "$dir/tiny.raw" --raw 3,3,3,uint16 -o "$dir/s0.pfm" $opts | peak)
$mpi "$umbra_mpi" render "$dir/big.raw" --raw 256,256,256,uint16 -o "$dir/r.pfm" $opts > "$dir/r.json"
R=$(peak < "$dir/r.json")
r0=$($mpi "$umbra_mpi" render "$dir/tiny.raw" --raw 3,3,3,uint16 -o "$dir/r0.pfm" $opts | peak)
rows=$(grep -c '"read_whole":false' "$dir/r.json" || true)
echo "umbra render: peak $S MiB, floor $s0 MiB; umbra-mpi -np 4: largest rank peak $R MiB, floor $r0 MiB; $rows of 4 ranks read only their rows"
[ "$rows" -eq 4 ] || { echo "FAIL: not every rank read only its brick"; exit 1; }
awk -v S="$S" -v s0="$s0" -v R="$R" -v r0="$r0" 'BEGIN {
    ratio = (R - r0) / (S - s0)
    printf "above the floors: a rank %.1f MiB, the single process %.1f MiB: %.2fx (limit 0.35); absolute %.2fx\n",
           R - r0, S - s0, ratio, R / S
    exit !(ratio <= 0.35)
}'
