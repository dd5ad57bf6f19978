#!/bin/sh
# test_channels_cli.sh UMBRA -- --channel N:TF on the command line and in
# scene files: a MetaImage's two channels render and differ from either
# alone, a scene renders what its options render, the carotid's three
# velocity components render as three channels, and 5 channels, a
# component the file lacks, --tf or --component with --channel and a
# projection are refused with one sentence. --rgba draws RGBA and RGB
# MetaImages in their own colours and refuses other counts.
umbra="$1"
top="$(dirname "$0")/../.."
data="$top/../shared/data"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0; checks=0
ok() { checks=$((checks+1)); if ! eval "$1"; then fails=$((fails+1)); echo "FAILED: $2" >&2; fi; }

# A 16^3 MetaImage of 2 interleaved uint8 channels: a slab low in x in
# channel 0, one high in x in channel 1.
python3 -c "
import sys
b = bytearray(2 * 16 ** 3)
for z in range(4, 12):
    for y in range(4, 12):
        for x in range(16):
            i = 2 * (x + 16 * (y + 16 * z))
            if 2 <= x < 7: b[i] = 200
            if 9 <= x < 14: b[i + 1] = 200
sys.stdout.buffer.write(bytes(b))" > "$tmp/two.raw"
printf 'ObjectType = Image\nNDims = 3\nDimSize = 16 16 16\nElementType = MET_UCHAR\nElementNumberOfChannels = 2\nElementDataFile = two.raw\n' > "$tmp/two.mhd"
echo '[{"Name":"red","RGBPoints":[0,1,0,0, 255,1,0,0],"Points":[0,0,0.5,0, 255,0.8,0.5,0]}]' > "$tmp/red.json"
echo '[{"Name":"blue","RGBPoints":[0,0,0,1, 255,0,0,1],"Points":[0,0,0.5,0, 255,0.8,0.5,0]}]' > "$tmp/blue.json"
r="--size 32x32 --shadows raymarch --quiet"

"$umbra" render "$tmp/two.mhd" $r --component 0 --tf "$tmp/red.json" -o "$tmp/c0.png"
"$umbra" render "$tmp/two.mhd" $r --channel 0:"$tmp/red.json" --channel 1:"$tmp/blue.json" -o "$tmp/both.png" \
    --save-scene "$tmp/s.json"
ok '[ -s "$tmp/both.png" ] && ! cmp -s "$tmp/c0.png" "$tmp/both.png"' "two MetaImage channels render, unlike channel 0 alone"
"$umbra" render "$tmp/two.mhd" $r --channel 0:"$tmp/red.json" -o "$tmp/one.png"
ok 'cmp -s "$tmp/c0.png" "$tmp/one.png"' "one channel renders as --component with --tf"
ok 'python3 -c "import json,sys; d=json.load(open(sys.argv[1])); c=d[\"channel\"]; assert len(c) == 2 and c[0].startswith(\"0:/\") and c[1].startswith(\"1:/\") and c[1].endswith(\"blue.json\"), d" "$tmp/s.json"' \
   "the saved scene lists the channels, TF files absolute"
"$umbra" render --scene "$tmp/s.json" -o "$tmp/scene.png"
ok 'cmp -s "$tmp/both.png" "$tmp/scene.png"' "the scene renders what its options render"
mkdir "$tmp/sub" && cp "$tmp/red.json" "$tmp/blue.json" "$tmp/sub/"
printf '{"input": "%s", "channel": ["0:red.json", "1:blue.json"], "size": "32x32", "shadows": "raymarch", "quiet": true}\n' \
    "$tmp/two.mhd" > "$tmp/sub/rel.json"
"$umbra" render --scene "$tmp/sub/rel.json" -o "$tmp/rel.png"
ok 'cmp -s "$tmp/both.png" "$tmp/rel.png"' "a scene's channel TF file is relative to the scene"

refuse() {   # refuse WHAT PATTERN ARGS...: exit 1, the message, no image
    what="$1"; pat="$2"; shift 2
    rm -f "$tmp/bad.png"
    "$umbra" render "$tmp/two.mhd" --size 32x32 -o "$tmp/bad.png" "$@" 2> "$tmp/err"; rc=$?
    ok '[ $rc -eq 1 ] && grep -q -- "$pat" "$tmp/err" && [ ! -e "$tmp/bad.png" ] && [ $(wc -l < "$tmp/err") -eq 1 ]' \
       "$what is refused ($(cat "$tmp/err"))"
}
refuse "a 5th channel" "at most 4" --channel 0:gray --channel 1:gray --channel 0:gray --channel 1:gray --channel 0:gray
refuse "a component the file lacks" "component" --channel 0:gray --channel 2:gray
refuse "--tf with --channel" "each channel has its own TF" --channel 0:gray --tf gray
refuse "--component with --channel" "the channels choose" --channel 0:gray --component 1
refuse "--mode mip with channels" "composite mode only" --channel 0:gray --channel 1:gray --mode mip
refuse "a channel without a TF" "N:TF" --channel 1
refuse "--channel N:labels" "label map" --channel 0:labels
ok '"$umbra" --help 2>&1 | grep -q -- "--channel N:TF"' "--help documents --channel"

# --rgba: a 16^3 RGBA MetaImage, red in its low-x half, blue in its high,
# opaque in a box; the same colours as RGB, its luminance (everywhere
# above 10) through an opaque --tf.
python3 -c "
import sys
for nc in (4, 3):
    b = bytearray(nc * 16 ** 3)
    for z in range(16):
        for y in range(16):
            for x in range(16):
                i = nc * (x + 16 * (y + 16 * z))
                inside = 3 <= x < 13 and 3 <= y < 13 and 3 <= z < 13
                b[i:i + 3] = bytes((255, 0, 0) if x < 8 else (0, 0, 255))
                if nc == 4: b[i + 3] = 255 if inside else 0
    open(sys.argv[1] + ('rgba.raw' if nc == 4 else 'rgb.raw'), 'wb').write(bytes(b))" "$tmp/"
for nc in 4 3; do
    name=$([ $nc -eq 4 ] && echo rgba || echo rgb)
    printf 'ObjectType = Image\nNDims = 3\nDimSize = 16 16 16\nElementType = MET_UCHAR\nElementNumberOfChannels = %d\nElementDataFile = %s.raw\n' $nc $name > "$tmp/$name.mhd"
done
echo '[{"Name":"a","RGBPoints":[0,1,1,1, 255,1,1,1],"Points":[0,0,0.5,0, 10,1,0.5,0, 255,1,0.5,0]}]' > "$tmp/opaque.json"
"$umbra" render "$tmp/rgba.mhd" --rgba --size 32x32 --shadows none --shading isotropic -o "$tmp/rgba.pfm" --save-scene "$tmp/r.json"
"$umbra" render "$tmp/rgb.mhd" --rgba --tf "$tmp/opaque.json" --quiet --size 32x32 --shadows none --shading isotropic -o "$tmp/rgb.pfm"
colours() {  # the red-only and blue-only pixels of a PFM, and any green
    python3 -c "
import struct, sys
d = open(sys.argv[1], 'rb').read()
parts = d.split(b'\n', 3)
w, h = map(int, parts[1].split())
px = struct.unpack('<%df' % (3 * w * h), parts[3][:12 * w * h])
red = sum(1 for i in range(w * h) if px[3 * i] > 0.3 and px[3 * i + 2] < 0.05)
blue = sum(1 for i in range(w * h) if px[3 * i + 2] > 0.3 and px[3 * i] < 0.05)
green = max(px[3 * i + 1] for i in range(w * h))
print(red, blue, green)" "$1"
}
for f in rgba rgb; do
    read red blue green <<EOF2
$(colours "$tmp/$f.pfm")
EOF2
    ok '[ "$red" -gt 30 ] && [ "$blue" -gt 30 ] && [ "$green" = "0.0" ]' \
       "--rgba ($f) draws the data's red and blue: $red red, $blue blue pixels, green up to $green"
done
ok 'python3 -c "import json,sys; assert json.load(open(sys.argv[1]))[\"rgba\"] is True" "$tmp/r.json"' "the scene keeps --rgba"
"$umbra" render --scene "$tmp/r.json" -o "$tmp/rscene.pfm"
ok 'cmp -s "$tmp/rgba.pfm" "$tmp/rscene.pfm"' "the --rgba scene renders what its options render"
rm -f "$tmp/bad.png"
"$umbra" render "$tmp/two.mhd" --rgba --size 32x32 -o "$tmp/bad.png" 2> "$tmp/err"; rc=$?
ok '[ $rc -eq 1 ] && grep -q "3 or 4 components" "$tmp/err" && [ ! -e "$tmp/bad.png" ]' "--rgba on 2 components is refused ($(cat "$tmp/err"))"
refuse "--rgba with --channel" "give one" --rgba --channel 0:gray
refuse "--rgba with --component" "the colours are components" --rgba --component 0

if [ -r "$data/carotid/carotid.vtk" ]; then
    tf="$top/docs/gallery/tf"
    for m in none raymarch lightvolume halfangle; do
        "$umbra" render "$data/carotid/carotid.vtk" --channel 0:"$tf/velocity-red.json" \
            --channel 1:"$tf/velocity-green.json" --channel 2:"$tf/velocity-blue.json" --shadows $m \
            --size 48x48 --quiet -o "$tmp/carotid-$m.png"
        ok '[ -s "$tmp/carotid-$m.png" ]' "the carotid's velocity as 3 channels, shadows $m"
    done
else
    echo "carotid: not found, skipped"
fi

echo "test_channels_cli: $checks checks, $fails failed"
[ $fails -eq 0 ]
