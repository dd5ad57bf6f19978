#!/bin/sh
# test_viewer.sh UMBRA HAVE_SDL2 -- umbra view under a virtual X server:
# the window shows a non-blank image; a mouse drag (xdotool) changes it;
# the screenshot key writes the next free umbra-view-NNN.png (never over an
# existing one) and that PNG is byte for byte what umbra render writes with
# the options the viewer prints; the window shows those very pixels; q
# closes it with exit status 0. Also a scripted run (--script, --frame-log),
# the load error, the error without the viewer program, and the keys o, b,
# c and l (marker, scalar bar, mode, label overlay), --channel, 2D-TF
# editing (the edited file read by the printed command), g and
# --save-tf2d, and --rgba on a VTK colour volume. Exits 77
# (skipped) without SDL2 or without Xvfb, xdotool, ImageMagick or python3.
umbra="$1"
have_sdl="$2"
skip() { echo "test_viewer: SKIP: $1"; exit 77; }
[ "$have_sdl" = ON ] || skip "umbra was built without SDL2 (install libsdl2-dev and rebuild)"
for t in Xvfb xdotool import compare convert python3; do
  command -v "$t" >/dev/null 2>&1 || skip "$t is not installed (apt-get install xvfb xdotool imagemagick)"
done

tmp=$(mktemp -d)
xvfb=""; viewer=""
cleanup() {
  [ -n "$viewer" ] && kill "$viewer" 2>/dev/null
  [ -n "$xvfb" ] && kill "$xvfb" 2>/dev/null
  wait 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
fails=0; checks=0
ok() { checks=$((checks+1)); if ! eval "$1"; then fails=$((fails+1)); echo "FAILED: $2" >&2; fi; }
gt() { python3 -c "import sys; sys.exit(not float(sys.argv[1]) > float(sys.argv[2]))" "$1" "$2" 2>/dev/null; }

# A synthetic volume: a soft ball above a soft slab (so it casts a shadow),
# 64x56x48 uint8, spacing 1,1,1.2.
python3 - "$tmp/vol.raw" <<'EOF'
import math, sys
nx, ny, nz = 64, 56, 48
def soft(d, w): return min(1.0, max(0.0, 0.5 - d / w))
out = bytearray(nx * ny * nz)
i = 0
for z in range(nz):
    for y in range(ny):
        for x in range(nx):
            ball = soft(math.sqrt((x - 30) ** 2 + (y - 26) ** 2 + ((z - 32) * 1.2) ** 2) - 11, 3)
            slab = soft(max(abs(x - 32) - 24, abs(y - 28) - 20, abs(z - 9) - 4), 2)
            out[i] = int(round(255 * max(ball, 0.7 * slab)))
            i += 1
open(sys.argv[1], "wb").write(out)
EOF
vol="$tmp/vol.raw"
raw="--raw 64,56,48,uint8 --spacing 1,1,1.2"

# The load error is umbra render's, word for word, and needs no display.
"$umbra" view "$tmp/missing.nrrd" > "$tmp/out" 2> "$tmp/err_view"; rc=$?
"$umbra" render "$tmp/missing.nrrd" -o "$tmp/x.png" 2> "$tmp/err_render"
ok '[ $rc -eq 1 ] && [ "$(wc -l < "$tmp/err_view")" -eq 1 ] && [ ! -s "$tmp/out" ]' "a missing file: one line on stderr, exit 1"
ok '[ "$(sed "s/^umbra view: //" "$tmp/err_view")" = "$(sed "s/^umbra render: //" "$tmp/err_render")" ]' \
   "the load error is umbra render's"

# A named view of a file without anatomical space: refused before a window
# opens, in umbra render's words.
"$umbra" view "$vol" $raw --view anterior > "$tmp/out" 2> "$tmp/err_named"; rc=$?
ok '[ $rc -eq 1 ] && grep -q "names no anatomical space.*--view AZ,EL" "$tmp/err_named"' \
   "a named view without space is refused ($(cat "$tmp/err_named"))"

# The viewer is a program of its own that umbra view runs: without it, one
# clear error.
UMBRA_VIEWER=/nonexistent/umbra_viewer "$umbra" view "$vol" $raw > "$tmp/out" 2> "$tmp/err_noviewer"; rc=$?
ok '[ $rc -eq 1 ] && [ "$(wc -l < "$tmp/err_noviewer")" -eq 1 ] && grep -q "cannot run the viewer /nonexistent/umbra_viewer" "$tmp/err_noviewer"' \
   "without its viewer program, umbra view says so in one line"

# A virtual X server on a free display (Xvfb picks it: -displayfd).
Xvfb -displayfd 3 -screen 0 640x480x24 -nolisten tcp 3> "$tmp/display" > "$tmp/xvfb.log" 2>&1 &
xvfb=$!
i=0
while [ ! -s "$tmp/display" ] && [ $i -lt 100 ]; do sleep 0.1; i=$((i+1)); done
[ -s "$tmp/display" ] || { cat "$tmp/xvfb.log" >&2; skip "Xvfb did not start"; }
DISPLAY=":$(head -n 1 "$tmp/display")"
export DISPLAY
# ... and answering. Under load (CI's ASan run, a busy host) the viewer has
# found no display right after Xvfb had named it, twice: so wait until the
# server answers (up to 30 s), before each run of the viewer.
display_up() {
  i=0
  while ! xdotool getdisplaygeometry >/dev/null 2>&1; do
    [ $i -lt 300 ] || return 1
    sleep 0.1; i=$((i+1))
  done
}
display_up || { cat "$tmp/xvfb.log" >&2; skip "Xvfb did not answer in 30 s"; }
# The software renderer (no OpenGL: nothing to leak, nothing to differ).
SDL_RENDER_DRIVER=software
export SDL_RENDER_DRIVER

W=256; H=192
size="--size ${W}x${H}"
view0="20,15"

# ---- interactive: xdotool drives the window.
mkdir "$tmp/run"
printf 'not a png: must survive\n' > "$tmp/run/umbra-view-000.png"
cp "$tmp/run/umbra-view-000.png" "$tmp/keep.png"
# The viewer, and its window (wid) once it shows (up to 15 s).
start_viewer() {
  (cd "$tmp/run" && exec "$umbra" view "$vol" $raw $size --view $view0) > "$tmp/stdout" 2> "$tmp/stderr" &
  viewer=$!
  wid=""
  i=0
  while [ -z "$wid" ] && [ $i -lt 150 ] && kill -0 "$viewer" 2>/dev/null; do
    wid=$(xdotool search --name '^umbra view' 2>/dev/null | head -n 1)
    [ -z "$wid" ] && sleep 0.1
    i=$((i+1))
  done
}
start_viewer
# A viewer that found no display although the server answered a moment
# before: the server's hiccup, not the viewer's; once more.
if [ -z "$wid" ] && grep -q "no display" "$tmp/stderr"; then
  echo "test_viewer: the viewer found no display; once more" >&2
  wait "$viewer" 2>/dev/null
  display_up && start_viewer
fi
ok '[ -n "$wid" ]' "the window opens"
[ -n "$wid" ] || { cat "$tmp/stderr" >&2; echo "test_viewer: $fails of $checks checks failed" >&2; exit 1; }

title() { xdotool getwindowname "$wid" 2>/dev/null; }
# Wait for the full-resolution frame whose title matches $1 (a case pattern).
wait_title() {
  i=0
  while [ $i -lt 600 ]; do
    # shellcheck disable=SC2254
    case "$(title)" in $1) return 0 ;; esac
    sleep 0.1; i=$((i+1))
  done
  echo "test_viewer: timed out; the title is '$(title)'" >&2
  return 1
}
full="* - ${W}x${H} step 0.5 | *"
# Pixels of the image area away from the overlay text (top lines, bottom message).
centre() { convert "$1" -crop "${W}x$((H - 70))+0+36" +repage "$2"; }

ok 'wait_title "* - view 20,15 - ${W}x${H} step 0.5 | *"' "the full-resolution frame comes"
import -window "$wid" "$tmp/c1.png"
ok '[ "$(identify -format %wx%h "$tmp/c1.png")" = "${W}x$((H + 112))" ]' "the window is the image plus the TF strip"
centre "$tmp/c1.png" "$tmp/c1c.png"
sd=$(convert "$tmp/c1c.png" -colorspace gray -format '%[fx:standard_deviation]' info:)
ok 'gt "$sd" 0.05' "the window shows a non-blank image (sd $sd)"

# Orbit: drag with the left button.
xdotool mousemove --window "$wid" 100 90 mousedown 1
for x in 110 120 130 140 150 160 170 180; do xdotool mousemove --window "$wid" $x 100; sleep 0.03; done
xdotool mouseup 1
ok 'wait_title "$full"' "a full frame after the drag"
case "$(title)" in *"view 20,15 "*) moved=0 ;; *) moved=1 ;; esac
ok '[ $moved -eq 1 ]' "the drag turned the camera ($(title))"
import -window "$wid" "$tmp/c2.png"
centre "$tmp/c2.png" "$tmp/c2c.png"
changed=$(compare -metric AE "$tmp/c1c.png" "$tmp/c2c.png" null: 2>&1)
ok 'gt "$changed" 500' "the image changed with the drag ($changed pixels)"

# Screenshot: p writes the next free name and says what it is.
xdotool windowfocus --sync "$wid" 2>/dev/null || xdotool windowfocus "$wid"
xdotool key p
i=0
while ! grep -q '^umbra view: saved ' "$tmp/stdout" && [ $i -lt 300 ]; do sleep 0.1; i=$((i+1)); done
ok 'grep -q "^umbra view: saved umbra-view-001.png$" "$tmp/stdout"' "p saves umbra-view-001.png (000 exists)"
ok 'cmp -s "$tmp/run/umbra-view-000.png" "$tmp/keep.png"' "an existing umbra-view-000.png is not touched"
cmdline=$(sed -n 's/^umbra view: the same image: umbra //p' "$tmp/stdout" | head -n 1)
ok '[ -n "$cmdline" ]' "the viewer prints the equivalent umbra render command"
(cd "$tmp/run" && eval "\"$umbra\" $cmdline -o ../ref.png")
# The viewer renders the same options through the same library calls, and
# images are bit-identical for any thread count: exact equality is expected.
ok 'cmp -s "$tmp/ref.png" "$tmp/run/umbra-view-001.png"' "the screenshot is byte for byte what umbra render writes"
import -window "$wid" "$tmp/c3.png"
centre "$tmp/c3.png" "$tmp/c3c.png"
centre "$tmp/ref.png" "$tmp/refc.png"
shown=$(compare -metric AE "$tmp/c3c.png" "$tmp/refc.png" null: 2>&1)
ok '! gt "$shown" 0 && [ -n "$shown" ]' "the window shows exactly the screenshot's pixels ($shown differ)"

# Quit.
xdotool key q
i=0
while kill -0 "$viewer" 2>/dev/null && [ $i -lt 300 ]; do sleep 0.1; i=$((i+1)); done
wait "$viewer"; rc=$?
viewer=""
ok '[ $rc -eq 0 ]' "q closes the window with exit status 0 (got $rc)"
ok '! grep -q "Sanitizer" "$tmp/stderr"' "no sanitizer reports"
[ $rc -eq 0 ] || cat "$tmp/stderr" >&2

# ---- scripted: --script and --frame-log.
cat > "$tmp/script" <<'EOF'
# from the full frame: a drag (about a second, so that a preview is shown
# while it lasts even under a sanitizer on a busy machine), wait for the
# full frame again, save it, quit
refine 60000
drag 60 60 160 90 12 80
refine 60000
screenshot scripted.png
quit
EOF
display_up
(cd "$tmp/run" && exec "$umbra" view "$vol" $raw $size --shadows lightvolume --script "$tmp/script" --frame-log) \
  > "$tmp/stdout2" 2> "$tmp/stderr2"
rc=$?
ok '[ $rc -eq 0 ]' "a scripted run exits 0 (got $rc)"
ok '! grep -q "Sanitizer" "$tmp/stderr2"' "no sanitizer reports in the scripted run"
ok 'python3 - "$tmp/stdout2" <<EOF
import json, sys
frames = [json.loads(l) for l in open(sys.argv[1]) if l.startswith("{")]
drag = [f for f in frames if f["dragging"] and f["current"]]
full = [f for f in frames if f["level"] == 2 and f["current"]]
assert drag and all(f["level"] == 0 and f["width"] < $W for f in drag), "previews while dragging"
assert full and full[-1]["width"] == $W and full[-1]["height"] == $H, "a full frame at the end"
EOF' "the frame log: reduced previews while dragging, the full frame after"
cmdline=$(sed -n 's/^umbra view: the same image: umbra //p' "$tmp/stdout2" | head -n 1)
(cd "$tmp/run" && eval "\"$umbra\" $cmdline -o ../ref2.png")
ok 'cmp -s "$tmp/ref2.png" "$tmp/run/scripted.png"' "the scripted screenshot (lightvolume, light fixed while orbiting) is umbra render's"
ok 'grep -q -- "--light-dir" "$tmp/stdout2"' "orbiting with lightvolume keeps the light fixed in the world"

# ---- T (shift+t) steps the presets backwards, t forwards; the printed
# command's numbers are the shortest that read back the same (0.2, not
# 0.20000000000000001).
cat > "$tmp/script3" <<'EOF'
key T
key T
key t
refine 60000
screenshot back.png
quit
EOF
display_up
(cd "$tmp/run" && exec "$umbra" view "$vol" $raw $size --shadows none --tf gray --script "$tmp/script3") \
  > "$tmp/stdout3" 2> "$tmp/stderr3"
rc=$?
"$umbra" presets | awk '{print $1}' > "$tmp/presets"
want=$(python3 -c "import sys; p=open(sys.argv[1]).read().split(); print(p[(p.index('gray') - 1) % len(p)])" "$tmp/presets")
cmdline3=$(sed -n 's/^umbra view: the same image: umbra //p' "$tmp/stdout3" | head -n 1)
ok '[ $rc -eq 0 ] && printf "%s\n" "$cmdline3" | grep -q -- "--tf $want "' \
   "T, T, t: the preset before gray ($want) (got: $(printf "%s" "$cmdline3" | grep -o -- "--tf [^ ]*"); $(cat "$tmp/stderr3"))"
ok 'printf "%s\n" "$cmdline3" | grep -q -- "--ambient 0.2 " && ! printf "%s\n" "$cmdline3" | grep -q "00000000"' \
   "the printed command's numbers are the shortest round trip ($cmdline3)"
(cd "$tmp/run" && eval "\"$umbra\" $cmdline3 -o ../ref3.png")
ok 'cmp -s "$tmp/ref3.png" "$tmp/run/back.png"' "the shortest-number command makes the viewer's image"
"$umbra" --help > "$tmp/help"
ok 'grep -q "t/T next/previous TF preset" "$tmp/help"' "--help lists T among the viewer keys"

# ---- named views: on a volume in LPS, key 3 is --view left (the printed
# command says so and makes the viewer's image); a drag then orbits from it.
printf 'NRRD0004\ntype: uchar\ndimension: 3\nsizes: 64 56 48\nspace: left-posterior-superior\nspace directions: (1,0,0) (0,1,0) (0,0,1.2)\nspace origin: (0,0,0)\nencoding: raw\ndata file: vol.raw\n' > "$tmp/lps.nhdr"
cat > "$tmp/script4" <<'EOF'
key 3
refine 60000
screenshot left.png
drag 60 60 100 60 4 20
refine 60000
screenshot orbit.png
quit
EOF
display_up
(cd "$tmp/run" && exec "$umbra" view "$tmp/lps.nhdr" $size --shadows none --script "$tmp/script4") \
  > "$tmp/stdout4" 2> "$tmp/stderr4"
rc=$?
cmdline4=$(sed -n 's/^umbra view: the same image: umbra //p' "$tmp/stdout4" | head -n 1)
ok '[ $rc -eq 0 ] && printf "%s\n" "$cmdline4" | grep -q -- "--view left "' "key 3 is the view from the left ($cmdline4; $(cat "$tmp/stderr4"))"
(cd "$tmp/run" && eval "\"$umbra\" $cmdline4 -o ../ref4.png")
ok 'cmp -s "$tmp/ref4.png" "$tmp/run/left.png"' "the viewer's left view is umbra render --view left's"
cmdline5=$(sed -n 's/^umbra view: the same image: umbra //p' "$tmp/stdout4" | sed -n 2p)
ok 'printf "%s\n" "$cmdline5" | grep -q -- "--view [0-9-]"' "a drag after a named view orbits in angles ($cmdline5)"
"$umbra" --help > "$tmp/help"
ok 'grep -q "1..6 view from anterior" "$tmp/help"' "--help lists the named-view keys"

# ---- o, b, c: the orientation marker (on at start, o turns it off), the
# scalar bar, the modes (c: composite, mip, minip, average; projections
# without shadows, composite again with the method it had). Each screenshot's
# printed command says so and makes the viewer's image.
cat > "$tmp/script6" <<'EOF'
refine 60000
screenshot k0.png
key o
refine 60000
screenshot k1.png
key b
refine 60000
screenshot k2.png
key c
refine 60000
screenshot k3.png
key c
refine 60000
screenshot k4.png
key c
refine 60000
screenshot k5.png
key c
refine 60000
screenshot k6.png
quit
EOF
display_up
(cd "$tmp/run" && exec "$umbra" view "$vol" $raw $size --shadows lightvolume --script "$tmp/script6") \
  > "$tmp/stdout6" 2> "$tmp/stderr6"
rc=$?
ok '[ $rc -eq 0 ]' "the o/b/c script exits 0 (got $rc; $(cat "$tmp/stderr6"))"
sed -n 's/^umbra view: the same image: umbra //p' "$tmp/stdout6" > "$tmp/cmds6"
cmd6() { sed -n "$1p" "$tmp/cmds6"; }
has6() { cmd6 "$1" | grep -q -- "$2"; }
ok '[ "$(wc -l < "$tmp/cmds6")" -eq 7 ]' "seven screenshots, seven commands"
ok 'has6 1 "--orientation-marker"' "the marker is on at start ($(cmd6 1))"
ok '! has6 2 "--orientation-marker" && ! has6 2 "--scalar-bar"' "o turns the marker off ($(cmd6 2))"
ok 'has6 3 "--scalar-bar" && ! has6 1 "--scalar-bar"' "b turns the scalar bar on ($(cmd6 3))"
ok 'has6 4 "--mode mip " && has6 4 "--shadows none "' "c: mip, without shadows ($(cmd6 4))"
ok 'has6 5 "--mode minip " && has6 5 "--shadows none "' "c c: minip ($(cmd6 5))"
ok 'has6 6 "--mode average " && has6 6 "--shadows none "' "c c c: average ($(cmd6 6))"
ok '! has6 7 "--mode " && has6 7 "--shadows lightvolume "' "c x4: composite with lightvolume again ($(cmd6 7))"
for k in 0 1 2 3 4 5 6; do
  c=$(cmd6 $((k + 1)))
  (cd "$tmp/run" && eval "\"$umbra\" $c -o ../refk$k.png")
  ok 'cmp -s "$tmp/refk$k.png" "$tmp/run/k$k.png"' "screenshot k$k is umbra render's with the printed options"
done
ok '! cmp -s "$tmp/run/k0.png" "$tmp/run/k1.png" && ! cmp -s "$tmp/run/k1.png" "$tmp/run/k2.png"' \
   "o and b change the image"
ok 'cmp -s "$tmp/run/k2.png" "$tmp/run/k6.png"' "back in composite: the image before the modes"
"$umbra" --help > "$tmp/help"
ok 'grep -q "c mode composite/mip/minip/average" "$tmp/help" && grep -q "o orientation marker" "$tmp/help" && grep -q "b scalar bar" "$tmp/help"' \
   "--help lists the c, o and b keys"

# ---- x: the crop box. A drag from the x-high face's handle moves that
# face in; the printed command has the box as --crop-index, and makes the
# viewer's image (half-angle slicing, the default, clips).
cat > "$tmp/script7" <<'EOF'
key x
refine 60000
screenshot x0.png
handle 1 -40 0 8
refine 60000
screenshot x1.png
quit
EOF
display_up
(cd "$tmp/run" && exec "$umbra" view "$vol" $raw $size --script "$tmp/script7") > "$tmp/stdout7" 2> "$tmp/stderr7"
rc=$?
ok '[ $rc -eq 0 ]' "the crop-box script exits 0 (got $rc; $(cat "$tmp/stderr7"))"
sed -n 's/^umbra view: the same image: umbra //p' "$tmp/stdout7" > "$tmp/cmds7"
cmd7() { sed -n "$1p" "$tmp/cmds7"; }
ok 'cmd7 1 | grep -q -- "--crop-index 0,63,0,55,0,47 "' "x turns on the whole box ($(cmd7 1))"
x1=$(cmd7 2 | sed -n 's/.*--crop-index 0,\([0-9.]*\),0,55,0,47 .*/\1/p')
ok '[ -n "$x1" ] && gt 60 "$x1" && gt "$x1" 20' "the drag moved x1 in ($(cmd7 2))"
for k in 0 1; do
  c=$(cmd7 $((k + 1)))
  (cd "$tmp/run" && eval "\"$umbra\" $c -o ../refx$k.png")
  ok 'cmp -s "$tmp/refx$k.png" "$tmp/run/x$k.png"' "crop screenshot x$k is umbra render's with the printed options"
done
ok '! cmp -s "$tmp/run/x0.png" "$tmp/run/x1.png"' "the dragged face changes the image"
"$umbra" --help > "$tmp/help"
ok 'grep -q "x crop box" "$tmp/help"' "--help lists the x key"

# ---- l: the label overlay (--labels) off and on again; the screenshots'
# commands carry --labels exactly while it is on.
python3 -c "
import sys
d = open(sys.argv[1], 'rb').read()
sys.stdout.buffer.write(bytes(1 if v > 128 else 0 for v in d))" "$vol" > "$tmp/lab.raw"
cat > "$tmp/script8" <<'EOF'
refine 60000
screenshot l0.png
key l
refine 60000
screenshot l1.png
key l
refine 60000
screenshot l2.png
quit
EOF
display_up
(cd "$tmp/run" && exec "$umbra" view "$vol" $raw $size --shadows raymarch --labels "$tmp/lab.raw" --script "$tmp/script8") \
  > "$tmp/stdout8" 2> "$tmp/stderr8"
rc=$?
ok '[ $rc -eq 0 ]' "the l script exits 0 (got $rc; $(cat "$tmp/stderr8"))"
sed -n 's/^umbra view: the same image: umbra //p' "$tmp/stdout8" > "$tmp/cmds8"
cmd8() { sed -n "$1p" "$tmp/cmds8"; }
ok 'cmd8 1 | grep -q -- "--labels" && ! cmd8 2 | grep -q -- "--labels" && cmd8 3 | grep -q -- "--labels"' \
   "l turns the overlay off and on ($(cmd8 2))"
for k in 0 1 2; do
  c=$(cmd8 $((k + 1)))
  (cd "$tmp/run" && eval "\"$umbra\" $c -o ../refl$k.png")
  ok 'cmp -s "$tmp/refl$k.png" "$tmp/run/l$k.png"' "screenshot l$k is umbra render's with the printed options"
done
ok '! cmp -s "$tmp/run/l0.png" "$tmp/run/l1.png" && cmp -s "$tmp/run/l0.png" "$tmp/run/l2.png"' "l changes the image and back"
ok 'grep -q "l label overlay" "$tmp/help"' "--help lists the l key"

# ---- channels: a 2-channel MetaImage of the volume and its bright part;
# the viewer draws both (its command carries both --channel options), c's
# projection draws channel 0 alone, and each screenshot is umbra render's.
python3 -c "
import sys
d = open(sys.argv[1], 'rb').read()
out = bytearray(2 * len(d))
out[0::2] = d
out[1::2] = bytes(255 if v > 128 else 0 for v in d)
open(sys.argv[2], 'wb').write(bytes(out))" "$vol" "$tmp/two.raw"
printf 'ObjectType = Image\nNDims = 3\nDimSize = 64 56 48\nElementSpacing = 1 1 1.2\nElementType = MET_UCHAR\nElementNumberOfChannels = 2\nElementDataFile = two.raw\n' > "$tmp/two.mhd"
cat > "$tmp/script9" <<'EOF'
refine 60000
screenshot k0.png
key c
refine 60000
screenshot k1.png
quit
EOF
display_up
(cd "$tmp/run" && exec "$umbra" view "$tmp/two.mhd" $size --shadows raymarch --channel 0:gray --channel 1:ct-bone \
  --script "$tmp/script9") > "$tmp/stdout9" 2> "$tmp/stderr9"
rc=$?
ok '[ $rc -eq 0 ]' "the channels script exits 0 (got $rc; $(cat "$tmp/stderr9"))"
sed -n 's/^umbra view: the same image: umbra //p' "$tmp/stdout9" > "$tmp/cmds9"
cmd9() { sed -n "$1p" "$tmp/cmds9"; }
ok 'cmd9 1 | grep -q -- "--channel 0:gray --channel 1:ct-bone" && ! cmd9 2 | grep -q -- "--channel" && cmd9 2 | grep -q -- "--component 0"' \
   "the channels' command keeps them, the projection's drops them ($(cmd9 1); $(cmd9 2))"
for k in 0 1; do
  c=$(cmd9 $((k + 1)))
  (cd "$tmp/run" && eval "\"$umbra\" $c -o ../refk$k.png")
  ok 'cmp -s "$tmp/refk$k.png" "$tmp/run/k$k.png"' "channels screenshot k$k is umbra render's with the printed options"
done

# ---- 2D TF editing: from a --tf2d file of two rectangles, tf2d-add puts
# a triangle at a pixel of the panel, ] and f change its opacity and
# colour, a click selects the first rectangle and tf2d-delete removes it.
# The screenshot's command reads the edited 2D TF from t1-tf2d.json and
# makes the viewer's image. Panel: x 10..246 over the values 0..255.
cat > "$tmp/two.json" <<'JSON'
{"tf2d": [{"type": "rect", "value": [20, 60], "gradient": [0, "inf"], "color": [1, 0.6, 0.3], "opacity": 0.5},
          {"type": "rect", "value": [140, 250], "gradient": [0, "inf"], "color": [0.3, 0.5, 1], "opacity": 0.7}]}
JSON
cat > "$tmp/script10" <<'SCRIPT'
refine 60000
screenshot t0.png
tf2d-add triangle 102 250
key ]
key f
click 47 240
tf2d-delete
refine 60000
screenshot t1.png
quit
SCRIPT
display_up
(cd "$tmp/run" && exec "$umbra" view "$vol" $raw $size --tf2d "$tmp/two.json" --script "$tmp/script10") \
  > "$tmp/stdout10" 2> "$tmp/stderr10"
rc=$?
ok '[ $rc -eq 0 ]' "the 2D-TF editing script exits 0 (got $rc; $(cat "$tmp/stderr10"))"
sed -n 's/^umbra view: the same image: umbra //p' "$tmp/stdout10" > "$tmp/cmds10"
cmd10() { sed -n "$1p" "$tmp/cmds10"; }
ok 'cmd10 1 | grep -q -- "--tf2d $tmp/two.json " && cmd10 2 | grep -q -- "--tf2d t1-tf2d.json "' \
   "the command reads the file given, then the edited one ($(cmd10 2))"
ok 'python3 - "$tmp/run/t1-tf2d.json" <<PY
import json, sys
w = json.load(open(sys.argv[1]))["tf2d"]
assert len(w) == 2, w
b = w[0]
assert b["type"] == "rect" and b["value"] == [140, 250] and b["opacity"] == 0.7 and b["color"] == [0.3, 0.5, 1], b
t = w[1]
assert t["type"] == "triangle" and abs(t["value"] - 99.4) < 1.2, t
assert abs(t["opacity"] - 0.55) < 1e-12 and t["color"] == [0.9, 0.1, 0.1], t
PY' "t1-tf2d.json: the second rectangle as given, the added triangle at value ~99 with opacity 0.55 and the next colour"
for k in 0 1; do
  c=$(cmd10 $((k + 1)))
  (cd "$tmp/run" && eval "\"$umbra\" $c -o ../reft$k.png")
  ok 'cmp -s "$tmp/reft$k.png" "$tmp/run/t$k.png"' "2D-TF screenshot t$k is umbra render's with the printed options"
done
ok '! cmp -s "$tmp/run/t0.png" "$tmp/run/t1.png"' "the edits change the image"

# ---- g without --tf2d: a first rectangle, A a triangle; --save-tf2d FILE
# takes the edited 2D TF (the command reads FILE); g off again drops it
# from the command; an edit after the last screenshot is written at exit.
cat > "$tmp/script11" <<'SCRIPT'
key g
key A
refine 60000
screenshot g0.png
key g
refine 60000
screenshot g1.png
key g
key [
refine 60000
quit
SCRIPT
display_up
(cd "$tmp/run" && exec "$umbra" view "$vol" $raw $size --shadows none --save-tf2d "$tmp/edit.json" \
  --script "$tmp/script11") > "$tmp/stdout11" 2> "$tmp/stderr11"
rc=$?
ok '[ $rc -eq 0 ]' "the g script exits 0 (got $rc; $(cat "$tmp/stderr11"))"
sed -n 's/^umbra view: the same image: umbra //p' "$tmp/stdout11" > "$tmp/cmds11"
cmd11() { sed -n "$1p" "$tmp/cmds11"; }
ok 'cmd11 1 | grep -q -- "--tf2d $tmp/edit.json " && ! cmd11 2 | grep -q -- "--tf2d"' \
   "g: the command reads --save-tf2d's file; g again: no 2D TF ($(cmd11 2))"
ok '[ ! -e "$tmp/run/g0-tf2d.json" ] && grep -q "^umbra view: saved the 2D TF $tmp/edit.json$" "$tmp/stdout11"' \
   "--save-tf2d: no file beside the screenshot, FILE written at exit"
ok 'python3 - "$tmp/edit.json" <<PY
import json, sys
w = json.load(open(sys.argv[1]))["tf2d"]
assert [x["type"] for x in w] == ["rect", "triangle"], w
assert w[0]["opacity"] == 0.5 and abs(w[1]["opacity"] - 0.45) < 1e-12, w
PY' "the file at exit: the first rectangle and the triangle, [ took its opacity to 0.45 ($(tr -d '\n' < "$tmp/edit.json"))"
tmpleft=$(ls "$tmp" | grep -c "edit.json.tmp")
ok '[ "$tmpleft" -eq 0 ]' "no temporary file left beside --save-tf2d's file"
# g0's command read edit.json as it was then: the same widgets, the opacity before [.
python3 -c "
import json, sys
d = json.load(open(sys.argv[1])); d['tf2d'][1]['opacity'] = 0.5
json.dump(d, open(sys.argv[2], 'w'))" "$tmp/edit.json" "$tmp/edit0.json"
c=$(cmd11 1 | sed "s|$tmp/edit.json|$tmp/edit0.json|")
(cd "$tmp/run" && eval "\"$umbra\" $c -o ../refg0.png")
ok 'cmp -s "$tmp/refg0.png" "$tmp/run/g0.png"' "g0 is umbra render's with its 2D TF"
c=$(cmd11 2)
(cd "$tmp/run" && eval "\"$umbra\" $c -o ../refg1.png")
ok 'cmp -s "$tmp/refg1.png" "$tmp/run/g1.png" && ! cmp -s "$tmp/run/g0.png" "$tmp/run/g1.png"' \
   "g1 (2D TF off) is umbra render's, and differs from g0"
"$umbra" --help > "$tmp/help"
ok 'grep -q "g 2D TF on/off" "$tmp/help" && grep -q -- "--save-tf2d FILE" "$tmp/help" && grep -q "tf2d-add rect|triangle" "$tmp/help"' \
   "--help lists g, --save-tf2d and the tf2d script commands"

# ---- --rgba: a VTK colour volume (COLOR_SCALARS, 4 components: a ball
# coloured by position, its alpha soft at the edge). Without --tf the
# alpha is the opacity and the command has no --tf; c is refused (colour
# from the data is composite only); t takes a preset over the alpha. And
# 3 components (RGB, the opacity the luminance through --tf gray).
python3 - "$tmp" <<'PY'
import math, sys
nx, ny, nz = 48, 40, 32
head = ("# vtk DataFile Version 3.0\ncolour\nBINARY\nDATASET STRUCTURED_POINTS\nDIMENSIONS %d %d %d\n"
        "SPACING 1 1 1\nORIGIN 0 0 0\nPOINT_DATA %d\n" % (nx, ny, nz, nx * ny * nz)).encode()
rgb, rgba = bytearray(), bytearray()
for z in range(nz):
    for y in range(ny):
        for x in range(nx):
            a = max(0.0, min(1.0, (13 - math.sqrt((x - 24) ** 2 + (y - 20) ** 2 + (z - 16) ** 2)) / 3))
            c = (round(255 * x / (nx - 1)), round(255 * y / (ny - 1)), round(255 * (1 - z / (nz - 1))))
            rgba += bytes(c + (round(255 * a),))
            rgb += bytes(round(v * a) for v in c)
open(sys.argv[1] + "/rgba.vtk", "wb").write(head + b"COLOR_SCALARS rgba 4\n" + bytes(rgba) + b"\n")
open(sys.argv[1] + "/rgb.vtk", "wb").write(head + b"COLOR_SCALARS rgb 3\n" + bytes(rgb) + b"\n")
PY
cat > "$tmp/script12" <<'SCRIPT'
refine 60000
screenshot r0.png
key c
key t
refine 60000
screenshot r1.png
quit
SCRIPT
printf 'refine 60000\nscreenshot r2.png\nquit\n' > "$tmp/script13"
display_up
(cd "$tmp/run" && exec "$umbra" view "$tmp/rgba.vtk" --rgba $size --shadows raymarch --script "$tmp/script12") \
  > "$tmp/stdout12" 2> "$tmp/stderr12"
rc=$?
display_up
(cd "$tmp/run" && exec "$umbra" view "$tmp/rgb.vtk" --rgba $size --script "$tmp/script13") \
  > "$tmp/stdout13" 2> "$tmp/stderr13"
rc13=$?
ok '[ $rc -eq 0 ] && [ $rc13 -eq 0 ]' "the --rgba scripts exit 0 (got $rc, $rc13; $(cat "$tmp/stderr12" "$tmp/stderr13"))"
sed -n 's/^umbra view: the same image: umbra //p' "$tmp/stdout12" "$tmp/stdout13" > "$tmp/cmds12"
cmd12() { sed -n "$1p" "$tmp/cmds12"; }
tf12=$(cmd12 2 | sed -n 's/.* --rgba --tf \([^ ]*\) .*/\1/p')
ok 'cmd12 1 | grep -q -- " --rgba " && ! cmd12 1 | grep -q -- "--tf "' "RGBA: --rgba, the alpha as the opacity, no --tf ($(cmd12 1))"
ok '[ -n "$tf12" ] && "$umbra" presets | awk "{print \$1}" | grep -qx -- "$tf12" && ! cmd12 2 | grep -q -- "--mode"' \
   "c is refused (composite only), t a preset over the alpha ($(cmd12 2))"
ok 'cmd12 3 | grep -q -- " --rgba --tf gray "' "RGB: --rgba with --tf gray ($(cmd12 3))"
for k in 0 1 2; do
  c=$(cmd12 $((k + 1)))
  (cd "$tmp/run" && eval "\"$umbra\" $c -o ../refr$k.png")
  ok 'cmp -s "$tmp/refr$k.png" "$tmp/run/r$k.png"' "--rgba screenshot r$k is umbra render's with the printed options"
done
centre "$tmp/run/r0.png" "$tmp/r0c.png"
sat=$(convert "$tmp/r0c.png" -colorspace HSL -channel G -separate -format '%[fx:maxima]' info:)
ok 'gt "$sat" 0.3' "the RGBA ball is coloured (the largest saturation $sat)"
ok '! cmp -s "$tmp/run/r0.png" "$tmp/run/r1.png"' "t changes the RGBA image"

[ $fails -eq 0 ] || { echo "--- viewer stderr:" >&2; cat "$tmp/stderr" "$tmp/stderr2" "$tmp/stderr3" "$tmp/stderr4" "$tmp/stderr6" "$tmp/stderr7" "$tmp/stderr8" "$tmp/stderr9" "$tmp/stderr10" "$tmp/stderr11" "$tmp/stderr12" "$tmp/stderr13" >&2; }
echo "test_viewer: $((checks - fails)) of $checks checks passed"
[ $fails -eq 0 ]
