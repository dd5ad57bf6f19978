#!/bin/sh
# make_rings.sh [UMBRA] -- the wood-grain pictures of issue #22, on the aorta
# CT of ../shared/data. rings-*: Slicer's CT-AAA, shadows none, zoomed 3x on
# the heart, at the default step 0.5 before (no jitter, post-classification),
# with jitter (the default), pre-integrated (at 0.5, and at step 1 with
# jitter), and the step-0.05 reference. rings-halfangle-*: ct-skin under
# half-angle slicing (the default shadow method), seen 30 degrees from above
# (bench LV-CTs' view), at step 0.5 post without and with jitter and
# pre-integrated, and the step-0.05 reference. UMBRA defaults to build/umbra.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
top=$(cd "$here/../.." && pwd)
umbra=${1:-$top/build/umbra}
ct=$top/../shared/data/totalseg_aorta_ct/ct_cropped.nii.gz
render() {  # name [options]
  name=$1; shift
  "$umbra" render "$ct" -o "$here/$name.png" --quiet "$@"
  echo "gallery: $name.png"
}
aaa="--tf CT-AAA --shadows none --zoom 3 --size 288x288"
render rings-post-step0.5          $aaa --jitter off --classify post
render rings-jitter-step0.5        $aaa --jitter on --classify post
render rings-preint-step0.5        $aaa --jitter off --classify preintegrated
render rings-preint-jitter-step1   $aaa --jitter on --classify preintegrated --step 1
render rings-reference-step0.05    $aaa --jitter off --classify post --step 0.05
skin="--tf ct-skin --shadows halfangle --view 0,30 --size 384x384"
render rings-halfangle-post-step0.5       $skin --jitter off --classify post
render rings-halfangle-jitter-step0.5     $skin --jitter on --classify post
render rings-halfangle-preint-step0.5     $skin --jitter off --classify preintegrated
render rings-halfangle-reference-step0.05 $skin --jitter off --classify post --step 0.05
