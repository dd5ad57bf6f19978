#!/bin/sh
# make_channels.sh [UMBRA] -- the channels picture of docs/gallery/: the
# carotid's blood velocity, its three components as three channels (x red,
# y green, z blue, each opaque where its component is fast either way), so
# a vessel's colour says which way the blood runs. UMBRA defaults to
# build/umbra.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
top=$(cd "$here/../.." && pwd)
umbra=${1:-$top/build/umbra}
data=$top/../shared/data
tf=$here/tf
"$umbra" render "$data/carotid/carotid.vtk" --channel 0:"$tf/velocity-red.json" \
    --channel 1:"$tf/velocity-green.json" --channel 2:"$tf/velocity-blue.json" --view 30,20 --zoom 1.1 \
    --shading isotropic --shadows raymarch --size 512x512 --quiet -o "$here/carotid-channels.png"
echo "gallery: carotid-channels.png"
