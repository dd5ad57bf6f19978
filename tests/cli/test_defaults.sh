#!/bin/sh
# test_defaults.sh UMBRA -- the warnings of umbra_tf_check on stderr: an HU
# preset on data that cannot be Hounsfield units, a TF whose opacity points
# all lie outside the data's range; none for matching data, none with
# --quiet, and the image is written all the same.
umbra="$1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0; checks=0
ok() { checks=$((checks+1)); if ! eval "$1"; then fails=$((fails+1)); echo "FAILED: $2" >&2; fi; }

# 16^3 volumes: a uint8 "CT" of 0..255, an int16 CT in HU (air -1000,
# tissue 40, bone 1200), float 0..1, int16 of 5000..6000.
python3 - "$tmp" <<'PY'
import struct, sys
d = sys.argv[1]
n = 16
def vals(f):
    return [f(i, j, k) for k in range(n) for j in range(n) for i in range(n)]
def r(i, j, k): return ((i - 8) ** 2 + (j - 8) ** 2 + (k - 8) ** 2) ** 0.5
open(d + "/u8.raw", "wb").write(bytes(vals(lambda i, j, k: max(0, min(255, int(255 - 30 * r(i, j, k)))))))
open(d + "/hu.raw", "wb").write(struct.pack("<%dh" % n**3, *vals(lambda i, j, k: 1200 if r(i, j, k) < 3 else 40 if r(i, j, k) < 6 else -1000)))
open(d + "/f.raw", "wb").write(struct.pack("<%df" % n**3, *vals(lambda i, j, k: max(0.0, 1 - r(i, j, k) / 8))))
open(d + "/hi.raw", "wb").write(struct.pack("<%dh" % n**3, *vals(lambda i, j, k: 5000 + int(1000 * max(0.0, 1 - r(i, j, k) / 8)))))
PY
cat > "$tmp/low.json" <<'J'
[{"Name": "low", "RGBPoints": [0, 1, 1, 1, 100, 1, 1, 1], "Points": [0, 0, 0.5, 0, 100, 1, 0.5, 0]}]
J

run() {   # run FILE TYPE TF [options]: stderr in $tmp/err, status in $rc
  f=$1; t=$2; tf=$3; shift 3
  rm -f "$tmp/o.png"
  "$umbra" render "$tmp/$f" --raw 16,16,16,$t --tf "$tf" --size 32x32 -o "$tmp/o.png" "$@" 2> "$tmp/err"; rc=$?
}

run u8.raw uint8 ct-bone
ok '[ $rc -eq 0 ] && [ -s "$tmp/o.png" ]' "ct-bone on uint8 still renders"
ok 'grep -q "warning:.*ct-bone.*Hounsfield.*uint8, range 0..255.*no value is below 0" "$tmp/err"' "ct-bone on uint8 0..255 warns, naming the mismatch"
run u8.raw uint8 ct-aaa
ok 'grep -q "warning:.*ct-aaa.*Hounsfield" "$tmp/err"' "Slicer's CT-AAA on uint8 warns"
run f.raw float ct-soft-tissue
ok 'grep -q "warning:.*ct-soft-tissue.*Hounsfield.*range 0..1" "$tmp/err"' "ct-soft-tissue on float 0..1 warns"
run u8.raw uint8 ct-bone --quiet
ok '[ $rc -eq 0 ] && [ ! -s "$tmp/err" ]' "--quiet: no warning"
run hu.raw int16 ct-bone
ok '[ $rc -eq 0 ] && ! grep -q warning "$tmp/err"' "ct-bone on a CT in HU: no warning"
run hu.raw int16 ct-skin
ok '! grep -q warning "$tmp/err"' "ct-skin on a CT in HU: no warning"
run u8.raw uint8 gray
ok '! grep -q warning "$tmp/err"' "gray: no warning"
run u8.raw uint8 mr-default
ok '! grep -q warning "$tmp/err"' "mr-default (not HU): no warning"
run hi.raw int16 "$tmp/low.json"
ok '[ $rc -eq 0 ] && grep -q "warning:.*no opacity point of.*(0..100) lies in the data.s range 5000..6000" "$tmp/err"' "a TF entirely below the data warns"
ok '! grep -q Hounsfield "$tmp/err"' "a file TF is not taken for HU"
run hi.raw int16 ct-bone
ok 'grep -q "Hounsfield.*does not meet -1024..3071" "$tmp/err" && grep -q "no opacity point of .ct-bone." "$tmp/err"' "ct-bone above the HU range: both warnings"
ok '[ $(wc -l < "$tmp/err") -eq 1 ]' "one line"
run u8.raw uint8 "$tmp/low.json"
ok '! grep -q warning "$tmp/err"' "a TF inside the data's range: no warning"

echo "test_defaults.sh: $checks checks, $fails failed"
[ $fails -eq 0 ]
