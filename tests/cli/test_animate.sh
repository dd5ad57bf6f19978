#!/bin/sh
# test_animate.sh UMBRA -- umbra render --turntable / --path (issue 23):
# N frames written, each equal to the single render at its view; key
# frames interpolated; names, patterns and movies; outputs checked before
# loading.
case "$1" in /*) umbra="$1" ;; *) umbra="$(pwd)/$1" ;; esac
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0; checks=0
: > "$tmp/err"
ok() { checks=$((checks+1)); if ! eval "$1"; then fails=$((fails+1)); echo "FAILED: $2" >&2; fi; }

# An off-centre blob, so that every view differs.
python3 - "$tmp/v.raw" <<'PY'
import math, struct, sys
n = 24
vals = bytearray()
for k in range(n):
    for j in range(n):
        for i in range(n):
            d = ((i - 15) ** 2 + (j - 10) ** 2 + (k - 12) ** 2) / 30.0
            vals.append(min(255, int(255 * math.exp(-d))))
open(sys.argv[1], "wb").write(bytes(vals))
PY
in="$tmp/v.raw --raw 24,24,24,uint8 --size 40x32 --quiet --shadows lightvolume"
single() { out=$1; shift; "$umbra" render $in -o "$out" "$@"; }

# 1. A turntable of 4: t_000..t_003, frame k the render at azimuth 90k.
"$umbra" render $in -o "$tmp/t.png" --turntable 4 --view 0,20
ok '[ "$(ls "$tmp" | grep -c "^t_00[0-3].png$")" -eq 4 ] && [ ! -e "$tmp/t_004.png" ]' "4 turntable frames ($(ls "$tmp"))"
for k in 0 1 2 3; do
  single "$tmp/s$k.png" --view $((90 * k)),20
  ok 'cmp -s "$tmp/t_00$k.png" "$tmp/s$k.png"' "turntable frame $k equals the render at azimuth $((90 * k))"
done
ok '! cmp -s "$tmp/t_000.png" "$tmp/t_001.png"' "turntable frames differ"
# With --view-dir the camera turns about --up: a quarter turn of -y about +z is +x.
"$umbra" render $in -o "$tmp/d.png" --turntable 4 --view-dir 0,1,0 --up 0,0,1
single "$tmp/dx.png" --view-dir -1,0,0 --up 0,0,1
ok 'cmp -s "$tmp/d_001.png" "$tmp/dx.png"' "a view-dir turntable turns about up"

# 2. Key frames: azimuth 0 -> 90 and zoom 1 -> 2 over 5 frames; frame 2 is halfway.
cat > "$tmp/p.json" <<'J'
{"frames": 5, "keys": [{"frame": 0, "azimuth": 0, "elevation": 10, "zoom": 1},
                       {"frame": 4, "azimuth": 90, "zoom": 2, "light_elevation": 20}]}
J
"$umbra" render $in -o "$tmp/p%02d.png" --path "$tmp/p.json"
ok '[ "$(ls "$tmp" | grep -c "^p0[0-4].png$")" -eq 5 ]' "5 path frames by the %02d pattern"
single "$tmp/k0.png" --view 0,10 --zoom 1 --light-elevation 20
single "$tmp/k2.png" --view 45,10 --zoom 1.5 --light-elevation 20
single "$tmp/k4.png" --view 90,10 --zoom 2 --light-elevation 20
ok 'cmp -s "$tmp/p00.png" "$tmp/k0.png"' "path frame 0 is the first key (a field set only by a later key is held before it)"
ok 'cmp -s "$tmp/p02.png" "$tmp/k2.png"' "path frame 2 is halfway between the keys"
ok 'cmp -s "$tmp/p04.png" "$tmp/k4.png"' "path frame 4 is the last key"

# 3. Refusals, before anything is loaded (the input does not exist).
refused() { "$umbra" render "$tmp/missing.nrrd" "$@" 2> "$tmp/err"; rc=$?; [ "$rc" -eq 1 ] && [ "$(wc -l < "$tmp/err")" -eq 1 ] && ! grep -q missing.nrrd "$tmp/err"; }
ok 'refused -o "$tmp/x%s.png" --turntable 3 && grep -q "pattern" "$tmp/err"' "a bad frame pattern ($(cat "$tmp/err"))"
ok 'refused -o "$tmp/nowhere/x.png" --turntable 3 && grep -q nowhere "$tmp/err"' "frames into a missing folder ($(cat "$tmp/err"))"
ok 'refused -o "$tmp/x.png" --turntable 3 --path "$tmp/p.json" && grep -q "give one" "$tmp/err"' "--turntable with --path ($(cat "$tmp/err"))"
ok 'refused -o "$tmp/x.mp4" && grep -q "needs frames" "$tmp/err"' "a movie of one frame ($(cat "$tmp/err"))"
echo '{"frames": 3, "keys": [{"frame": 0, "azimuht": 3}]}' > "$tmp/typo.json"
ok 'refused -o "$tmp/x.png" --path "$tmp/typo.json" && grep -q "typo.json.*azimuht" "$tmp/err"' "an unknown key field ($(cat "$tmp/err"))"
echo '{"frames": 3, "keys": [{"frame": 2}, {"frame": 1}]}' > "$tmp/order.json"
ok 'refused -o "$tmp/x.png" --path "$tmp/order.json" && grep -q "increasing" "$tmp/err"' "keys out of order ($(cat "$tmp/err"))"
ok 'refused -o "$tmp/x.png" --path "$tmp/none.json" && grep -q "none.json" "$tmp/err"' "a missing path file ($(cat "$tmp/err"))"
ok 'refused -o "$tmp/x.png" --turntable 0' "--turntable 0"

# 4. Movies through ffmpeg, when it is installed.
if command -v ffmpeg >/dev/null && command -v ffprobe >/dev/null; then
  "$umbra" render $in -o "$tmp/m.mp4" --turntable 6 --fps 12
  n=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of csv=p=0 "$tmp/m.mp4")
  ok '[ "$n" = 6 ]' "the mp4 has 6 frames ($n)"
  ok '[ -z "$(ls "$tmp" | grep -e "tmp-" -e "^m_")" ]' "no frames or temporary files left beside the movie ($(ls "$tmp"))"
  "$umbra" render $in -o "$tmp/m.webm" --turntable 4 --fps 12
  n=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of csv=p=0 "$tmp/m.webm")
  ok '[ "$n" = 4 ]' "the webm has 4 frames ($n)"
else
  echo "(ffmpeg not installed: the movie checks are skipped)"
fi
PATH=/nonexistent "$umbra" render "$tmp/missing.nrrd" -o "$tmp/m2.mp4" --turntable 3 2> "$tmp/err"
ok 'grep -q ffmpeg "$tmp/err" && [ ! -e "$tmp/m2.mp4" ]' "a movie without ffmpeg on the PATH is refused, nothing written ($(cat "$tmp/err"))"

echo "$checks checks, $fails failed"
[ "$fails" -eq 0 ]
