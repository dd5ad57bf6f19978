#!/bin/sh
# test_numbers.sh UMBRA -- every number the command line, a scene file or a
# viewer script gives is read whole and range-checked (issue 26, item 7):
# no wrap past 2^32, no list cut at a fixed length, no overflow to inf;
# each refusal is one line on stderr, exit 1, and no output.
case "$1" in /*) umbra="$1" ;; *) umbra="$(pwd)/$1" ;; esac
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0; checks=0
ok() { checks=$((checks+1)); if ! eval "$1"; then fails=$((fails+1)); echo "FAILED: $2" >&2; fi; }
zeros() { python3 -c "import sys; sys.stdout.write('0' * int(sys.argv[1]))" "$1"; }

printf '\000\001\002\003\004\005\006\007\010\011\012\013' > "$tmp/v.raw"
r="--raw 3,2,2,uint8"
render() { "$umbra" render "$tmp/v.raw" $r --size 24x20 --quiet "$@"; }
render -o "$tmp/ref.png" --light-dir 1,1,1
refused() {  # description, then options: exit 1, one line, no image
  desc="$1"; shift
  rm -f "$tmp/out.png"
  render -o "$tmp/out.png" "$@" > /dev/null 2> "$tmp/err"; rc=$?
  ok '[ $rc -eq 1 ] && [ "$(wc -l < "$tmp/err")" -eq 1 ] && [ ! -e "$tmp/out.png" ]' \
     "$desc: exit $rc, stderr: $(head -c 300 "$tmp/err")"
}

# --size: each side parsed whole, no wrap past 2^31 or 2^32.
for s in 4294967297x64 64x4294967297 2147483648x64 18446744073709551617x2 32769x1 0x64 -1x64 64x 64x64x \
         x64 1e3x64 " 64x64" "64x64 " 64X64 +64x64; do
  refused "--size '$s'" --size "$s"
done
render -o "$tmp/s.png" --size 00000000000000000000000000031x17
ok '[ "$(python3 -c "import struct,sys; d=open(sys.argv[1],\"rb\").read(24); print(*struct.unpack(\">II\", d[16:24]))" "$tmp/s.png")" = "31 17" ]' \
   "--size with leading zeros is read whole"

# Lists: 100,000 zeros after 1,1,1 overflow and are refused; a valid list
# longer than 255 characters is read whole.
refused "--light-dir 1,1,1 and 100000 zeros" --light-dir "1,1,1$(zeros 100000)"
render -o "$tmp/long.png" --light-dir "1,1,1$(zeros 300)e-300" 2> "$tmp/err"
ok 'cmp -s "$tmp/long.png" "$tmp/ref.png"' "a 310-character --light-dir is read whole ($(cat "$tmp/err"))"
render -o "$tmp/long2.png" --light-dir "0.$(zeros 400)1e401,1,1" 2> "$tmp/err"
ok 'cmp -s "$tmp/long2.png" "$tmp/ref.png"' "a long first value of --light-dir is read whole ($(cat "$tmp/err"))"
"$umbra" render "$tmp/v.raw" --raw "$(zeros 300)3,2,2,uint8" --size 24x20 --quiet --light-dir 1,1,1 -o "$tmp/raw.png" 2> "$tmp/err"
ok 'cmp -s "$tmp/raw.png" "$tmp/ref.png"' "a 310-character --raw is read whole ($(cat "$tmp/err"))"
refused "--raw dimension past 2^63" --raw 3,2,99999999999999999999,uint8
refused "--raw dimension 2^32+3" --raw 4294967299,2,2,uint8

# Every number option refuses overflow, inf, nan and out-of-range values.
for o in --ambient --diffuse --specular --shininess --gradient-scale --step --opacity-unit --ert \
         --parallel-scale --zoom --perspective --light-elevation --light-azimuth --light-intensity \
         --density-scale --phase-g --light-blur --light-grid-scale --threads --light-buffer; do
  for v in 1e999 -1e999 inf nan 1e-999x 1e308; do
    refused "$o $v" $o $v
  done
done
for o in --view-dir --up --light-dir --light-color --background --spacing --origin; do
  for v in 1,1,1e999 nan,1,1 1,inf,1 1,1 1,1,1,1 1,,1 "1,1,$(zeros 5000)1e999"; do
    refused "$o '$(printf %.40s "$v")'" $o "$v"
  done
done
for o in --view --pan; do
  for v in 1e999,0 0,nan 1 1,2,3 1e7,0; do refused "$o $v" $o $v; done
done
refused "--up 0,0,0" --up 0,0,0
refused "--view-dir too short to normalize" --view-dir 1e-200,0,0
"$umbra" probe "$tmp/v.raw" 1e999 0 0 $r > /dev/null 2> "$tmp/err"; rc=$?
ok '[ $rc -eq 1 ] && [ "$(wc -l < "$tmp/err")" -eq 1 ]' "probe 1e999 refused ($(cat "$tmp/err"))"

# Scene files: numbers range-checked, strings and lists of any length whole.
cat > "$tmp/size.json" <<JSON
{"input": "v.raw", "raw": "3,2,2,uint8", "output": "out.png", "size": [4294967297, 64]}
JSON
rm -f "$tmp/out.png"
"$umbra" render --scene "$tmp/size.json" 2> "$tmp/err"; rc=$?
ok '[ $rc -eq 1 ] && [ "$(wc -l < "$tmp/err")" -eq 1 ] && [ ! -e "$tmp/out.png" ]' "scene size 2^32+1 refused ($(cat "$tmp/err"))"
cat > "$tmp/inf.json" <<JSON
{"input": "v.raw", "raw": "3,2,2,uint8", "output": "out.png", "step": 1e999}
JSON
"$umbra" render --scene "$tmp/inf.json" 2> "$tmp/err"; rc=$?
ok '[ $rc -eq 1 ] && [ "$(wc -l < "$tmp/err")" -eq 1 ] && grep -q "inf.json" "$tmp/err" && grep -q "step" "$tmp/err"' \
   "scene number out of range named with its file and key ($(cat "$tmp/err"))"
long="1,1,1$(zeros 4200)e-4200"
cat > "$tmp/long.json" <<JSON
{"input": "v.raw", "raw": "3,2,2,uint8", "output": "scene.png", "size": [24, 20], "quiet": true,
 "light-dir": "$long"}
JSON
"$umbra" render --scene "$tmp/long.json" 2> "$tmp/err"
ok 'cmp -s "$tmp/scene.png" "$tmp/ref.png"' "a 4,211-character scene value is read whole ($(head -c 300 "$tmp/err"))"

# Viewer scripts (read before any window opens): ranges, and no long line
# read as two.
if "$umbra" view 2>&1 | grep -q "SDL2"; then
  echo "test_numbers: the viewer is not built; its script checks skipped"
else
  for line in "wheel 1e300" "wheel 1e999" "drag 0 0 10 10 1e12" "drag 0 0 1e300 10 3" "drag 0 0 10 10 2.5" \
              "wait 1e300" "refine 1e999"; do
    printf '%s\nquit\n' "$line" > "$tmp/s.txt"
    "$umbra" view "$tmp/v.raw" $r --script "$tmp/s.txt" > /dev/null 2> "$tmp/err"; rc=$?
    ok '[ $rc -eq 1 ] && grep -q "s.txt:1:.*not a valid number" "$tmp/err"' "script '$line' refused ($(cat "$tmp/err"))"
  done
  { printf 'wait 1'; python3 -c "print(' ' * 1100 + 'wheel')"; echo quit; } > "$tmp/s.txt"
  "$umbra" view "$tmp/v.raw" $r --script "$tmp/s.txt" > /dev/null 2> "$tmp/err"; rc=$?
  ok '[ $rc -eq 1 ] && grep -q "s.txt:1:.*longer" "$tmp/err"' "a script line too long refused, not read as two ($(cat "$tmp/err"))"
fi

echo "test_numbers: $checks checks, $fails failed"
[ $fails -eq 0 ]
