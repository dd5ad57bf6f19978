#!/bin/sh
# test_iso_cli.sh UMBRA -- --mode iso on the command line: it renders,
# shadows default to raymarch, a saved scene keeps the mode, the values
# and the opacities and renders the same image; lightvolume renders it;
# bad combinations are refused with a message; --help documents it.
umbra="$1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0; checks=0
ok() { checks=$((checks+1)); if ! eval "$1"; then fails=$((fails+1)); echo "FAILED: $2" >&2; fi; }
refused() {   # refused WORD ARGS...: exit 1, no image, a message with WORD
    word="$1"; shift
    rm -f "$tmp/bad.png"
    "$umbra" demo --size 16x16 "$@" -o "$tmp/bad.png" > /dev/null 2> "$tmp/err"; rc=$?
    ok '[ $rc -eq 1 ] && [ ! -e "$tmp/bad.png" ] && grep -q -- "$word" "$tmp/err"' "refused ($word): $* (rc $rc: $(cat "$tmp/err"))"
}

d="--size 48x48 --shading phong"
"$umbra" demo $d --mode iso --iso 0.3 -o "$tmp/x.png" --stats --json > "$tmp/stats" 2> /dev/null
ok '[ -s "$tmp/x.png" ]' "demo --mode iso --iso 0.3 writes an image"
ok 'grep -q "\"shadows\":\"raymarch\"" "$tmp/stats"' "iso's shadows default to raymarch"
"$umbra" demo $d --mode iso --iso 0.15,0.4 --iso-opacity 0.4,1 -o "$tmp/a.png" --save-scene "$tmp/s.json" > /dev/null
ok 'python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d[\"mode\"]==\"iso\" and d[\"iso\"]==[0.15,0.4] and d[\"iso-opacity\"]==[0.4,1], d" "$tmp/s.json"' "the scene keeps mode, values and opacities"
"$umbra" demo --scene "$tmp/s.json" -o "$tmp/b.png" > /dev/null
ok 'cmp -s "$tmp/a.png" "$tmp/b.png"' "the scene renders the same image"
"$umbra" demo $d --mode iso --iso 0.15,0.4 -o "$tmp/c.png" > /dev/null
ok '! cmp -s "$tmp/a.png" "$tmp/c.png"' "the opacities change the image"
"$umbra" demo $d --mode iso --iso 0.3 --shadows none -o "$tmp/n.png" > /dev/null
ok '! cmp -s "$tmp/x.png" "$tmp/n.png"' "shadows none differs from raymarch"
refused "needs --mode iso" --iso 0.3
refused "needs the surfaces' values" --mode iso
refused "at most 4" --mode iso --iso 0.1,0.2,0.3,0.4,0.5
refused "one per value" --mode iso --iso 0.1,0.2 --iso-opacity 0.5
refused "\[0,1\]" --mode iso --iso 0.1 --iso-opacity 1.5
"$umbra" demo $d --mode iso --iso 0.3 --shadows halfangle -o "$tmp/h.png" > /dev/null
ok '[ -s "$tmp/h.png" ] && ! cmp -s "$tmp/h.png" "$tmp/n.png"' "halfangle renders iso, with shadows"
"$umbra" demo $d --mode iso --iso 0.3 --shadows lightvolume -o "$tmp/l.png" > /dev/null
ok '[ -s "$tmp/l.png" ] && ! cmp -s "$tmp/l.png" "$tmp/n.png"' "lightvolume renders iso, with shadows"
"$umbra" demo $d --mode iso --iso 0.3 --shadows lightvolume --clip 1,0,0,0 -o "$tmp/lc.png" > /dev/null
ok '[ -s "$tmp/lc.png" ]' "lightvolume with --clip under iso"
ok '"$umbra" --help 2>&1 | grep -q -- "--iso-opacity"' "--help lists --iso-opacity"
ok '"$umbra" --help 2>&1 | grep -q -- "--mode iso --iso"' "--help lists --mode iso"
echo "test_iso_cli: $checks checks, $fails failed"
[ $fails -eq 0 ]
