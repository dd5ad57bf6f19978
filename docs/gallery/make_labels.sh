#!/bin/sh
# make_labels.sh [UMBRA] -- the label-map pictures of docs/gallery/: the
# abdominal CT (TotalSegmentator's example) opened by a clipping plane with
# its segmentation overlaid (its own table of 117 labels), and the frog's
# tissue labels drawn alone (--tf labels, the palette). UMBRA defaults to
# build/umbra.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
top=$(cd "$here/../.." && pwd)
umbra=${1:-$top/build/umbra}
data=$top/../shared/data
# LPS: y runs from -311 (anterior) to -11; the plane keeps y >= -161, the
# posterior half, so the cut face shows the organs' sections. Label
# opacity 0.8: at 1 the shadowed labels speckle at the default step
# (docs/NOTES.md, "Weak: opaque labels under shadows").
"$umbra" render "$data/totalseg_example/example_ct_sm.nii.gz" --tf ct-bone --label-opacity 0.8 \
    --labels "$data/totalseg_example/example_seg.nii.gz" --clip 0,-1,0,161 --shadows raymarch \
    --view -30,35 --zoom 1.2 --size 512x512 --quiet -o "$here/abdomen-labels.png"
echo "gallery: abdomen-labels.png"
"$umbra" render "$data/frogtissue/frogtissue.mhd" --tf labels --view 30,35 --shadows raymarch \
    --size 512x512 --quiet -o "$here/frog-labels.png"
echo "gallery: frog-labels.png"
