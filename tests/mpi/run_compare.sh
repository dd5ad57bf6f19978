#!/bin/sh
# run_compare.sh UMBRA UMBRA_MPI NP INPUT DIR [render options]
#
# NP = ref: umbra render's images of the options (--shadows none unless
# they name another) on a black and a white background, into DIR (the
# fixture of the others).
# NP a number: umbra-mpi render under mpirun -np NP, the same two images,
# against the reference: relative RMSE at most 1e-4 and the same covered
# pixels (compare_pfm.py).
set -eu
# hwloc's GL plugin (libhwloc-plugins) makes mpirun open the X displays it
# finds: one that goes away meanwhile (the viewer tests' Xvfb) kills it.
export HWLOC_COMPONENTS=-gl
umbra=$1; umbra_mpi=$2; np=$3; input=$4; dir=$5
shift 5
here=$(dirname "$0")
mkdir -p "$dir"
if [ "$np" = ref ]; then
    "$umbra" render "$input" -o "$dir/ref-black.pfm" --shadows none "$@"
    exec "$umbra" render "$input" -o "$dir/ref-white.pfm" --shadows none --background 1,1,1 "$@"
fi
mpi="mpirun --oversubscribe --allow-run-as-root -np $np"
$mpi "$umbra_mpi" render "$input" -o "$dir/np$np-black.pfm" --stats "$@" > "$dir/np$np-stats.json"
# The raw-encoded copies (make_raw_case.sh): every rank read only its
# brick's rows; the gzip NRRDs (make_gz_case.py), .nii.gz and zlib
# MetaImage, the one-piece zlib VTIs: every rank inflated only up to its
# brick's end (VTI: only its blocks).
case "$input" in
*/raw/*.mhd|*/raw/*.nrrd|*/raw/*.raw|*/raw/*.nii|*/gz/*.nrrd|*/gz/*.nhdr|*.nii.gz|*/frogtissue.mhd|*.vti)
    rows=$(grep -c '"read_whole":false' "$dir/np$np-stats.json" || true)
    if [ "$rows" -ne "$np" ]; then
        echo "FAIL: $rows of $np ranks read only their brick"; cat "$dir/np$np-stats.json"; exit 1
    fi;;
esac
$mpi "$umbra_mpi" render "$input" -o "$dir/np$np-white.pfm" --background 1,1,1 "$@"
exec python3 "$here/compare_pfm.py" "$dir/ref-black.pfm" "$dir/np$np-black.pfm" "$dir/ref-white.pfm" "$dir/np$np-white.pfm"
