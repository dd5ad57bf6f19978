#!/bin/sh
# make_rings_halfangle.sh [UMBRA] -- the aorta CT of ../shared/data with
# ct-skin under half-angle slicing (the default shadow method), seen 30
# degrees from above (bench LV-CTs' view), at the default step 0.5:
# post-classification and pre-integrated, and the step-0.05 reference
# (post). UMBRA defaults to build/umbra.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
top=$(cd "$here/../.." && pwd)
umbra=${1:-$top/build/umbra}
ct=$top/../shared/data/totalseg_aorta_ct/ct_cropped.nii.gz
render() {  # name [options]
  name=$1; shift
  "$umbra" render "$ct" -o "$here/$name.png" --tf ct-skin --shadows halfangle --view 0,30 --size 384x384 --quiet "$@"
  echo "gallery: $name.png"
}
render rings-halfangle-post-step0.5       --classify post
render rings-halfangle-preint-step0.5     --classify preintegrated
render rings-halfangle-reference-step0.05 --classify post --step 0.05
