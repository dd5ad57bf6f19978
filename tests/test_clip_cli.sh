#!/bin/sh
# test_clip_cli.sh UMBRA -- --clip and --crop on the command line and in
# scene files: a scene's "clip" list of planes renders what the repeated
# option renders; --save-scene keeps every plane; half-angle slicing and the
# light volume clip too.
umbra="$1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0; checks=0
ok() { checks=$((checks+1)); if ! eval "$1"; then fails=$((fails+1)); echo "FAILED: $2" >&2; fi; }

python3 -c "import sys; sys.stdout.buffer.write(bytes((i * 7) % 251 for i in range(16 * 16 * 16)))" > "$tmp/v.raw"
r="--raw 16,16,16,uint8 --size 24x24 --shadows raymarch"
"$umbra" render "$tmp/v.raw" $r -o "$tmp/a.png" --clip 1,0,0,8 --clip 0,1,1,12 --save-scene "$tmp/s.json" > /dev/null
"$umbra" render "$tmp/v.raw" $r -o "$tmp/full.png"
ok '! cmp -s "$tmp/a.png" "$tmp/full.png"' "the planes change the image"
ok 'python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d[\"clip\"]==[[1,0,0,8],[0,1,1,12]], d" "$tmp/s.json"' "the saved scene keeps both planes"
"$umbra" render --scene "$tmp/s.json" -o "$tmp/b.png"
ok 'cmp -s "$tmp/a.png" "$tmp/b.png"' "a scene's list of planes renders what the repeated --clip renders"
cat > "$tmp/one.json" <<JSON
{"input": "$tmp/v.raw", "raw": "16,16,16,uint8", "size": [24, 24], "shadows": "raymarch",
 "clip": [1, 0, 0, 8], "output": "$tmp/c.png"}
JSON
"$umbra" render --scene "$tmp/one.json"
"$umbra" render "$tmp/v.raw" $r -o "$tmp/d.png" --clip 1,0,0,8
ok 'cmp -s "$tmp/c.png" "$tmp/d.png"' "a scene's single plane"
"$umbra" render "$tmp/v.raw" $r -o "$tmp/e.png" --crop-index 0,8,0,16,0,16 --clip-shadows keep
ok '[ -s "$tmp/e.png" ]' "--crop-index with --clip-shadows keep"
"$umbra" render "$tmp/v.raw" --raw 16,16,16,uint8 --size 24x24 --shadows halfangle -o "$tmp/f.png" --clip 1,0,0,8
ok '[ -s "$tmp/f.png" ]' "half-angle (the default method) with --clip"
"$umbra" render "$tmp/v.raw" --raw 16,16,16,uint8 --size 24x24 --shadows lightvolume -o "$tmp/g.png" --clip 1,0,0,8
ok '[ -s "$tmp/g.png" ]' "lightvolume with --clip (light through the cut)"
ok '"$umbra" --help 2>&1 | grep -q -- "--clip-shadows"' "--help lists --clip-shadows"
echo "test_clip_cli: $checks checks, $fails failed"
[ $fails -eq 0 ]
