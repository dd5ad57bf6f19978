#!/bin/sh
# test_labels_cli.sh UMBRA -- --labels, --label-table, --label-opacity and
# --tf labels on the command line and in scene files: the overlay changes
# the image, label opacity 0 leaves it as it was, a scene renders what its
# options render, and a label map on another grid, of float data or with a
# projection is refused with one sentence.
umbra="$1"
data="$(dirname "$0")/../../../shared/data"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0; checks=0
ok() { checks=$((checks+1)); if ! eval "$1"; then fails=$((fails+1)); echo "FAILED: $2" >&2; fi; }

# A 16^3 ramp and, on its grid, labels 1 and 5 side by side.
python3 -c "import sys; sys.stdout.buffer.write(bytes((i * 7) % 251 for i in range(16 ** 3)))" > "$tmp/v.raw"
python3 -c "
import sys
b = bytearray(16 ** 3)
for z in range(4, 12):
    for y in range(4, 12):
        for x in range(2, 14):
            b[x + 16 * (y + 16 * z)] = 1 if x < 8 else 5
sys.stdout.buffer.write(bytes(b))" > "$tmp/lab.raw"
python3 -c "
import struct, sys
sys.stdout.buffer.write(b'NRRD0004\\ntype: float\\ndimension: 3\\nsizes: 16 16 16\\nencoding: raw\\nendian: little\\n\\n')
sys.stdout.buffer.write(struct.pack('<4096f', *([1.0] * 4096)))" > "$tmp/f.nrrd"
echo '{"1": [1, 0, 0, 1, "red"], "5": [0, 0, 1, 1, "blue"]}' > "$tmp/t.json"
r="--raw 16,16,16,uint8 --size 32x32 --shadows raymarch"

"$umbra" render "$tmp/v.raw" $r -o "$tmp/plain.png"
"$umbra" render "$tmp/v.raw" $r -o "$tmp/over.png" --labels "$tmp/lab.raw" --label-table "$tmp/t.json" \
    --label-opacity 0.7 --save-scene "$tmp/s.json"
ok '[ -s "$tmp/over.png" ] && ! cmp -s "$tmp/plain.png" "$tmp/over.png"' "the overlay changes the image"
"$umbra" render "$tmp/v.raw" $r -o "$tmp/zero.png" --labels "$tmp/lab.raw" --label-table "$tmp/t.json" --label-opacity 0
ok 'cmp -s "$tmp/plain.png" "$tmp/zero.png"' "--label-opacity 0 renders the volume alone"
ok 'python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d[\"labels\"].startswith(\"/\") and d[\"label-table\"].startswith(\"/\") and d[\"label-opacity\"] == 0.7, d" "$tmp/s.json"' \
   "the saved scene keeps the label options, paths absolute"
"$umbra" render --scene "$tmp/s.json" -o "$tmp/scene.png"
ok 'cmp -s "$tmp/over.png" "$tmp/scene.png"' "the scene renders what its options render"
"$umbra" render "$tmp/lab.raw" --raw 16,16,16,uint8 --size 32x32 --tf labels -o "$tmp/self.png"
ok '[ -s "$tmp/self.png" ]' "--tf labels renders a label map alone (the palette)"
"$umbra" render "$tmp/lab.raw" --raw 16,16,16,uint8 --size 32x32 --tf labels --label-table "$tmp/t.json" -o "$tmp/self2.png"
ok '[ -s "$tmp/self2.png" ] && ! cmp -s "$tmp/self.png" "$tmp/self2.png"' "--tf labels takes --label-table"

"$umbra" render "$tmp/f.nrrd" --size 32x32 -o "$tmp/bad1.png" --labels "$tmp/f.nrrd" 2> "$tmp/err"; rc=$?
ok '[ $rc -eq 1 ] && grep -q "integers" "$tmp/err" && [ ! -e "$tmp/bad1.png" ]' "a float label map is refused"
"$umbra" render "$tmp/v.raw" --raw 16,16,16,uint8 --size 32x32 -o "$tmp/bad2.png" --labels "$tmp/lab.raw" --mode mip 2> "$tmp/err"; rc=$?
ok '[ $rc -eq 1 ] && grep -q "composite" "$tmp/err" && [ ! -e "$tmp/bad2.png" ]' "--labels with --mode mip is refused"
"$umbra" render "$tmp/v.raw" $r -o "$tmp/bad3.png" --label-table "$tmp/t.json" 2> "$tmp/err"; rc=$?
ok '[ $rc -eq 1 ] && grep -q -- "--labels" "$tmp/err"' "--label-table alone is refused"
"$umbra" render "$tmp/v.raw" $r -o "$tmp/bad4.png" --labels "$tmp/lab.raw" --label-opacity 2 2> "$tmp/err"; rc=$?
ok '[ $rc -eq 1 ] && grep -q "label-opacity" "$tmp/err"' "--label-opacity 2 is refused"
ok '"$umbra" --help 2>&1 | grep -q -- "--label-table"' "--help lists the label options"

if [ -d "$data/totalseg_example" ] && [ -d "$data/frogtissue" ]; then
    ct="$data/totalseg_example/example_ct_sm.nii.gz"; seg="$data/totalseg_example/example_seg.nii.gz"
    "$umbra" render "$ct" --tf ct-bone --labels "$seg" --size 48x48 -o "$tmp/ct.png" --quiet
    ok '[ -s "$tmp/ct.png" ]' "the CT with its segmentation"
    for m in none raymarch lightvolume halfangle; do
        "$umbra" render "$ct" --tf ct-bone --labels "$seg" --size 48x48 --shadows $m -o "$tmp/s1.png" --quiet
        "$umbra" render "$ct" --tf ct-bone --labels "$seg" --size 48x48 --shadows $m -o "$tmp/s2.png" --quiet --no-empty-skip
        ok 'cmp -s "$tmp/s1.png" "$tmp/s2.png"' "$m: empty-space skipping with labels leaves the image as it is"
    done
    "$umbra" render "$ct" --labels "$data/frogtissue/frogtissue.mhd" --size 48x48 -o "$tmp/bad5.png" --quiet 2> "$tmp/err"; rc=$?
    ok '[ $rc -eq 1 ] && grep -q "frogtissue.mhd" "$tmp/err" && grep -q "example_ct_sm" "$tmp/err" && [ $(wc -l < "$tmp/err") -eq 1 ]' \
       "a label map on another grid: one sentence naming both files"
fi
echo "test_labels_cli: $checks checks, $fails failed"
[ $fails -eq 0 ]
