#!/bin/sh
# test_tf2d_cli.sh UMBRA -- --tf2d FILE on the command line: it renders and
# changes the image, a saved scene keeps the file and renders the same
# image; a missing or bad file is refused naming the file; bad
# combinations are refused; --help documents it.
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

cat > "$tmp/edge.json" <<'JSON'
{"tf2d": [{"type": "rect", "value": [0.02, 1], "gradient": [1, "inf"], "color": [1, 0.6, 0.3], "opacity": 0.6},
          {"type": "triangle", "value": 0.3, "width": 0.2, "gradient_max": 20, "color": [0.3, 0.5, 1], "opacity": 0.4}]}
JSON
printf '{"tf2d": [{"type": "rect", "value": [1, 0], "color": [1, 1, 1], "opacity": 0.5}]}' > "$tmp/inverted.json"
printf '{"tf2d": [{"type": "rect", "value": [0, 1], "color": [1, 1, 1]}]}' > "$tmp/noopacity.json"

d="--size 48x48"
"$umbra" demo $d -o "$tmp/plain.png" > /dev/null
"$umbra" demo $d --tf2d "$tmp/edge.json" -o "$tmp/a.png" --save-scene "$tmp/s.json" > /dev/null
ok '[ -s "$tmp/a.png" ] && ! cmp -s "$tmp/a.png" "$tmp/plain.png"' "--tf2d renders and changes the image"
ok 'python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d[\"tf2d\"]==sys.argv[2], d" "$tmp/s.json" "$(realpath "$tmp/edge.json")"' "the scene keeps the 2D TF's absolute path"
"$umbra" demo --scene "$tmp/s.json" -o "$tmp/b.png" > /dev/null
ok 'cmp -s "$tmp/a.png" "$tmp/b.png"' "the scene renders the same image"
for s in raymarch lightvolume none; do
    "$umbra" demo $d --tf2d "$tmp/edge.json" --shadows $s -o "$tmp/$s.png" > /dev/null
    ok '[ -s "$tmp/$s.png" ]' "--tf2d with --shadows $s"
done
refused "$tmp/missing.json" --tf2d "$tmp/missing.json"
refused "$tmp/inverted.json.*inverted" --tf2d "$tmp/inverted.json"
refused "$tmp/noopacity.json.*no \"opacity\"" --tf2d "$tmp/noopacity.json"
refused "composite rendering only" --tf2d "$tmp/edge.json" --mode mip --shadows none
refused "classify post" --tf2d "$tmp/edge.json" --classify preintegrated --shadows raymarch
ok '"$umbra" --help 2>&1 | grep -q -- "--tf2d FILE"' "--help lists --tf2d"
echo "test_tf2d_cli: $checks checks, $fails failed"
[ $fails -eq 0 ]
