#!/bin/sh
# test_faults.sh UMBRA UMBRA_MPI DATA TMPDIR
#
# umbra-mpi under mpirun -np 3 with a missing file, a truncated file, an
# option refused before loading and two found wrong after it (by umbra-mpi, by
# the renderer), and a light volume whose grid one rank cannot allocate
# (ulimit -v on rank 0 alone, mpirun's MPMD form) while the others enter
# the sweep: every case exits non-zero within 10 s with exactly one message
# naming a rank, and leaves nothing in the output folder.
set -u
# hwloc's GL plugin (libhwloc-plugins) makes mpirun open the X displays it
# finds: one that goes away meanwhile (the viewer tests' Xvfb) kills it.
export HWLOC_COMPONENTS=-gl
umbra=$1; umbra_mpi=$2; data=$3; tmp=$4
rm -rf "$tmp"; mkdir -p "$tmp/out"
fail=0
"$umbra" convert "$data/hydrogen/hydrogen.vti" "$tmp/h.nrrd" || exit 1
size=$(wc -c < "$tmp/h.nrrd")
head -c $((size / 2)) "$tmp/h.nrrd" > "$tmp/truncated.nrrd"

common="-o $tmp/out/img.png --size 64x64 --threads 1"
check() {   # NAME EXPECT_IN_MESSAGE ARGS...
    name=$1; want=$2; shift 2
    start=$(date +%s)
    timeout 10 mpirun --oversubscribe --allow-run-as-root -np 3 "$umbra_mpi" render "$@" $common \
        > "$tmp/stdout" 2> "$tmp/stderr"
    verdict "$name" "$want" $?
}
# Rank 0 under a 2 GB address-space limit, ranks 1 and 2 without: the
# bonsai's grid at 8 nodes per voxel is 5.7 GB a rank (light along z: the
# first layer, which each rank fills before the sweep, is contiguous).
check_sweep() {   # NAME EXPECT_IN_MESSAGE ARGS...
    name=$1; want=$2; shift 2
    start=$(date +%s)
    timeout 10 mpirun --oversubscribe --allow-run-as-root -np 1 sh -c "ulimit -v 2000000; exec $umbra_mpi render $* $common" \
        : -np 2 "$umbra_mpi" render "$@" $common > "$tmp/stdout" 2> "$tmp/stderr"
    verdict "$name" "$want" $?
}
verdict() {   # NAME EXPECT_IN_MESSAGE RC
    name=$1; want=$2; rc=$3
    took=$(( $(date +%s) - start ))
    msgs=$(grep -c '^umbra-mpi: rank [0-9]*: ' "$tmp/stderr")
    left=$(ls -A "$tmp/out")
    if [ "$rc" -eq 0 ] || [ "$rc" -eq 124 ] || [ "$msgs" -ne 1 ] || [ -n "$left" ] || ! grep -q "$want" "$tmp/stderr"; then
        echo "FAIL $name: exit $rc after ${took}s, $msgs messages, left: '$left'"
        cat "$tmp/stderr"
        fail=1
    else
        echo "ok   $name: exit $rc after ${took}s: $(grep '^umbra-mpi: rank' "$tmp/stderr")"
    fi
}
check missing "does-not-exist" "$tmp/does-not-exist.nrrd"
check truncated "truncated.nrrd" "$tmp/truncated.nrrd"
check early-option "shadows none or lightvolume" "$data/hydrogen/hydrogen.vti" --shadows raymarch
check late-view "anterior" "$data/hydrogen/hydrogen.vti" --view anterior
check late-mode "composite" "$data/hydrogen/hydrogen.vti" --mode mip
check_sweep sweep-grid "rank 0: the .* light grid would need" "$data/bonsai/bonsai.vti" --shadows lightvolume \
    --light-grid-scale 8 --light-dir 0,0,1
exit $fail
