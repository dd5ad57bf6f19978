#!/bin/sh
# simd_twin.sh UMBRA_MPI DATA DIR
#
# A brick render's vector march (march_simd.h's brick points) is the twin
# of its scalar loop (render_ray.c's cast_brick_ray): umbra-mpi's images
# with --simd scalar and with the widest vector code this machine runs are
# the same bytes, for none and lightvolume, with clipping and perspective.
set -eu
export HWLOC_COMPONENTS=-gl
umbra_mpi=$1; data=$2; dir=$3
mkdir -p "$dir"
mpi="mpirun --oversubscribe --allow-run-as-root -np 3"
fails=0
run() {   # name, options...
    name=$1; shift
    for simd in scalar auto; do
        $mpi "$umbra_mpi" render -o "$dir/$name-$simd.pfm" --size 128x128 --threads 1 --simd $simd "$@"
    done
    if cmp -s "$dir/$name-scalar.pfm" "$dir/$name-auto.pfm"; then
        echo "ok: $name, vector and scalar brick renders are the same bytes"
    else
        echo "FAIL: $name, vector and scalar brick renders differ"; fails=$((fails + 1))
    fi
}
run bonsai-none "$data/bonsai/bonsai.vti" --view 30,20
run bonsai-lv "$data/bonsai/bonsai.vti" --view -50,30 --shadows lightvolume --light-grid-scale 0.5
run engine-clip "$data/engine/engine.vti" --view -40,35 --perspective 35 --clip 1,0.3,0.2,140 --shadows lightvolume
run aorta "$data/totalseg_aorta_ct/ct_cropped.nii.gz" --tf ct-bone --view 120,-25 --jitter off
[ "$fails" -eq 0 ]
