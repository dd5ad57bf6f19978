#!/bin/sh
# test_cli.sh UMBRA -- the command-line contract of DESIGN 7: probe, info,
# presets, help, and clean failures (one line on stderr, exit 1, no output).
umbra="$1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0; checks=0
ok() { checks=$((checks+1)); if ! eval "$1"; then fails=$((fails+1)); echo "FAILED: $2" >&2; fi; }

# A 3x2x2 uint8 raw volume with values 0..11.
printf '\000\001\002\003\004\005\006\007\010\011\012\013' > "$tmp/v.raw"
r="--raw 3,2,2,uint8"
ok '[ "$("$umbra" probe "$tmp/v.raw" 0.5 0 0 $r)" = "0.5" ]' "probe between voxels 0 and 1"
ok '[ "$("$umbra" probe "$tmp/v.raw" 2 1 1 $r)" = "11" ]' "probe at the far corner"
ok '[ "$("$umbra" probe "$tmp/v.raw" 1 0.5 0.5 $r)" = "5.5" ]' "probe in the middle"
"$umbra" probe "$tmp/v.raw" 3 0 0 $r > "$tmp/out" 2> "$tmp/err"; rc=$?
ok '[ $rc -eq 1 ] && grep -q outside "$tmp/err" && [ ! -s "$tmp/out" ]' "probe outside says so and fails"

"$umbra" info "$tmp/v.raw" $r --json > "$tmp/info.json"
ok 'grep -q "\"dims\":\[3,2,2\]" "$tmp/info.json"' "info --json dims"
ok 'grep -q "\"type\":\"uint8\"" "$tmp/info.json"' "info --json type"
ok 'grep -q "\"range\":\[0,11\]" "$tmp/info.json"' "info --json range"
ok 'grep -q "\"mean\":5.5" "$tmp/info.json"' "info --json mean"
ok 'grep -q "\"spacing\":\[1,1,1\]" "$tmp/info.json" && grep -q "\"origin\":\[0,0,0\]" "$tmp/info.json"' "info --json spacing, origin"
ok 'python3 -c "import json,sys; json.load(open(sys.argv[1]))" "$tmp/info.json"' "info --json is valid JSON"
"$umbra" info "$tmp/v.raw" $r --spacing 2,3,4 --origin 1,2,3 --json > "$tmp/info2.json"
ok 'grep -q "\"spacing\":\[2,3,4\]" "$tmp/info2.json" && grep -q "\"origin\":\[1,2,3\]" "$tmp/info2.json"' "--spacing/--origin"

for p in gray ct-bone ct-soft-tissue ct-skin mr-default cloud; do
  ok '"$umbra" presets | grep -q "^$p "' "preset $p listed"
done
"$umbra" --help > "$tmp/help"
for o in --tf --shadows --shading --ambient --diffuse --specular --shininess --size --step --opacity-unit \
         --view --view-dir --up --parallel-scale --perspective --light-elevation --light-azimuth --light-dir \
         --light-intensity --light-color --density-scale --phase-g --background --threads --stats --raw --simd; do
  ok 'grep -q -- "$o" "$tmp/help"' "--help documents $o"
done

# Rendering works and --stats is one JSON line.
"$umbra" render "$tmp/v.raw" $r -o "$tmp/a.png" --size 32x24 --stats > "$tmp/stats" 2> "$tmp/err"
ok '[ -s "$tmp/a.png" ] && [ $(wc -l < "$tmp/stats") -eq 1 ]' "render writes a PNG and one stats line"
ok 'python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d[\"samples\"]>0 and \"ms_render\" in d" "$tmp/stats"' "stats JSON"
ok 'python3 -c "import sys; d=open(sys.argv[1],\"rb\").read(); assert d[:8]==b\"\\x89PNG\\r\\n\\x1a\\n\"" "$tmp/a.png"' "PNG signature"
"$umbra" render "$tmp/v.raw" $r -o "$tmp/a.pfm" --size 32x24
ok '[ "$(head -c 2 "$tmp/a.pfm")" = "PF" ] && [ $(stat -c %s "$tmp/a.pfm") -eq $((14 + 32*24*12)) ]' "PFM size"

# Every level of vector code gives the same image; --stats says which ran.
for level in scalar avx2 avx512; do
  "$umbra" render "$tmp/v.raw" $r -o "$tmp/simd_$level.png" --size 32x24 --simd $level --stats > "$tmp/simd_stats"
  ok 'cmp -s "$tmp/a.png" "$tmp/simd_$level.png"' "--simd $level renders the default image"
  ok 'grep -q "\"simd\":\"[a-z0-9]*\"" "$tmp/simd_stats"' "--stats names the vector code (--simd $level)"
done
ok '! "$umbra" render "$tmp/v.raw" $r -o "$tmp/x.png" --simd sse9 2> "$tmp/err" && grep -q "simd must be" "$tmp/err" && [ ! -e "$tmp/x.png" ]' "--simd rejects an unknown level"

# Scene files: the same image as the options; relative paths from the scene's folder.
mkdir -p "$tmp/scenes/data"
cp "$tmp/v.raw" "$tmp/scenes/data/v.raw"
"$umbra" render "$tmp/v.raw" $r -o "$tmp/direct.png" --size 20x16 --view 30,20 --tf ct-bone --shadows lightvolume --chromatic
cat > "$tmp/scenes/s.json" <<JSON
{"input": "data/v.raw", "raw": "3,2,2,uint8", "output": "out.png", "size": [20, 16],
 "view": [30, 20], "tf": "ct-bone", "shadows": "lightvolume", "chromatic": true}
JSON
(cd / && "$umbra" render --scene "$tmp/scenes/s.json")
ok 'cmp -s "$tmp/direct.png" "$tmp/scenes/out.png"' "a scene renders what its options render, paths relative to it"
"$umbra" render "$tmp/v.raw" $r -o "$tmp/direct.png" --size 20x16 --view 30,20 --save-scene "$tmp/saved.json" > /dev/null
rm -f "$tmp/direct2.png"
"$umbra" render --scene "$tmp/saved.json" -o "$tmp/direct2.png"
ok 'cmp -s "$tmp/direct.png" "$tmp/direct2.png"' "--save-scene then --scene gives the same image"
ok 'python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d[\"size\"]==[20,16] and d[\"view\"]==[30,20] and d[\"input\"].startswith(\"/\")" "$tmp/saved.json"' "saved scene content"
echo '{"input": "x.raw", "scene": "y.json"}' > "$tmp/bad_scene.json"
"$umbra" render --scene "$tmp/bad_scene.json" -o "$tmp/keep.png" 2> "$tmp/err"; rc=$?
ok '[ $rc -eq 1 ] && grep -q bad_scene.json "$tmp/err"' "a scene cannot include a scene"

# convert: raw -> NRRD keeps type, spacing, origin and values.
"$umbra" convert "$tmp/v.raw" "$tmp/v.nrrd" $r --spacing 2,3,4 --origin 1,2,3
"$umbra" info "$tmp/v.nrrd" --json > "$tmp/nrrd.json"
ok 'grep -q "\"type\":\"uint8\"" "$tmp/nrrd.json" && grep -q "\"spacing\":\[2,3,4\]" "$tmp/nrrd.json" && grep -q "\"origin\":\[1,2,3\]" "$tmp/nrrd.json" && grep -q "\"range\":\[0,11\]" "$tmp/nrrd.json"' "convert to NRRD keeps type, spacing, origin, range"
ok '[ "$("$umbra" probe "$tmp/v.nrrd" 1 0.5 0.5)" = "5.5" ]' "the NRRD holds the same values"

# Failures: one line naming the problem, exit 1, no output, an existing file untouched.
cp "$tmp/a.png" "$tmp/keep.png"
check_fail() {  # description, then the command
  desc="$1"; shift
  "$@" > /dev/null 2> "$tmp/err"; rc=$?
  ok '[ $rc -eq 1 ] && [ $(wc -l < "$tmp/err") -eq 1 ]' "$desc: exit $rc, stderr: $(cat "$tmp/err")"
}
check_fail "missing input" "$umbra" render "$tmp/nope.nrrd" -o "$tmp/keep.png"
ok 'grep -q "nope.nrrd" "$tmp/err"' "the error names the file"
check_fail "unknown option" "$umbra" render "$tmp/v.raw" $r -o "$tmp/keep.png" --bogus
check_fail "bad step" "$umbra" render "$tmp/v.raw" $r -o "$tmp/keep.png" --step -1
check_fail "bad size" "$umbra" render "$tmp/v.raw" $r -o "$tmp/keep.png" --size 0x10
check_fail "bad shadows" "$umbra" render "$tmp/v.raw" $r -o "$tmp/keep.png" --shadows soft
check_fail "bad tf" "$umbra" render "$tmp/v.raw" $r -o "$tmp/keep.png" --tf nosuchpreset
check_fail "bad extension" "$umbra" render "$tmp/v.raw" $r -o "$tmp/x.jpg"
check_fail "raw too short" "$umbra" render "$tmp/v.raw" --raw 4,4,4,uint16 -o "$tmp/keep.png"
check_fail "unknown command" "$umbra" frobnicate
# Spacings a thousand times apart would sample the coarse axis thousands
# of times per voxel (a NIfTI mutant with spacing 2,65536,2 rendered for
# minutes): refused in a line.
check_fail "extreme anisotropy" "$umbra" render "$tmp/v.raw" $r --spacing 1,2000,1 -o "$tmp/aniso.png" --quiet
ok 'grep -q "differ by a factor" "$tmp/err"' "extreme anisotropy is named as such"
ok '"$umbra" render "$tmp/v.raw" $r --spacing 1,500,1 -o "$tmp/aniso.png" --size 16x16 --quiet' "a factor of 500 still renders"
ok '"$umbra" frobnicate 2>&1 | grep -q "render, view, info, probe, demo, convert, presets"' "the unknown-command message lists every command"
check_fail "unwritable output" "$umbra" render "$tmp/v.raw" $r -o "$tmp/no/such/dir/x.png"
ok 'cmp -s "$tmp/a.png" "$tmp/keep.png"' "an existing output survives failed renders"
ok '[ ! -e "$tmp/x.jpg" ] && [ -z "$(ls "$tmp" | grep tmp-)" ]' "no partial or temporary files left"

# Identical output bytes for any thread count, every method (PNG and PFM).
for m in none halfangle lightvolume raymarch; do
  for t in 1 2 7; do
    "$umbra" render "$tmp/v.raw" $r -o "$tmp/t$t.pfm" --size 40x30 --view 20,30 --shadows $m --threads $t
  done
  ok 'cmp -s "$tmp/t1.pfm" "$tmp/t2.pfm" && cmp -s "$tmp/t1.pfm" "$tmp/t7.pfm"' "$m: same bytes for 1, 2 and 7 threads"
done

# The demo at whole quarter turns, where the trigonometry leaves components
# of 1e-16 instead of 0: the light buffer's range map once wrote out of
# bounds at azimuth 180 (found by the bench's turntable).
for view in 0,-30 90,60 180,-30 180,60 270,0; do
  ok '"$umbra" demo --view $view --size 96x80 --quiet -o "$tmp/q.png"' "demo at --view $view"
done

# Interrupted renders leave no partial output and keep an existing file intact.
# A shell starts a background job with SIGINT ignored, and umbra keeps an
# inherited SIG_IGN: dfl, run as a background job (it execs), starts it
# with the default actions instead.
dfl() { exec python3 -c 'import os, signal, sys
for s in (signal.SIGINT, signal.SIGQUIT, signal.SIGTERM, signal.SIGHUP): signal.signal(s, signal.SIG_DFL)
os.execv(sys.argv[1], sys.argv[1:])' "$@"; }
for sig in INT TERM; do
  cp "$tmp/keep.png" "$tmp/sig.png"
  dfl "$umbra" render "$tmp/v.raw" $r -o "$tmp/sig.png" --size 3000x3000 --shadows raymarch --step 0.01 --quiet &
  pid=$!
  # Signal umbra itself, not the python that is still setting it up (which
  # would ignore it and leave a render of many minutes running).
  n=0
  while [ "$(readlink "/proc/$pid/exe" 2>/dev/null)" != "$(readlink -f "$umbra")" ] && [ $n -lt 200 ]; do
    sleep 0.1; n=$((n + 1))
  done
  sleep 0.5
  kill -$sig $pid
  wait $pid; rc=$?
  ok '[ $rc -gt 128 ]' "SIG$sig ends the render (status $rc)"
  ok 'cmp -s "$tmp/sig.png" "$tmp/keep.png"' "SIG$sig: the existing output is untouched"
  ok '[ -z "$(ls "$tmp" | grep tmp-)" ]' "SIG$sig: no temporary file left"
done

echo "test_cli: $checks checks, $fails failed"
[ $fails -eq 0 ]
