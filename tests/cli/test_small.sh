#!/bin/sh
# test_small.sh UMBRA -- the smaller command-line contracts (issue 22, item
# 6): the output path is checked before anything is loaded or rendered;
# --up with --view AZ,EL is refused, not ignored; colours are range-checked;
# a missing TF file is named as missing.
case "$1" in /*) umbra="$1" ;; *) umbra="$(pwd)/$1" ;; esac
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0; checks=0
ok() { checks=$((checks+1)); if ! eval "$1"; then fails=$((fails+1)); echo "FAILED: $2" >&2; fi; }
one_line_fail() { [ "$1" -eq 1 ] && [ "$(wc -l < "$tmp/err")" -eq 1 ]; }

printf '\000\001\002\003\004\005\006\007\010\011\012\013' > "$tmp/v.raw"
r="--raw 3,2,2,uint8"
render() { "$umbra" render "$tmp/v.raw" $r --size 24x20 --quiet "$@"; }

# 1. The output path, before loading: a missing input is not even looked at
# (its error would name the input), and a huge render fails at once.
touch "$tmp/afile"
mkdir "$tmp/dir.png"
for out in "$tmp/nowhere/out.png" "$tmp/afile/out.png" "$tmp/dir.png" "$tmp/out.jpg" "$tmp/out"; do
  "$umbra" render "$tmp/missing.nrrd" -o "$out" 2> "$tmp/err"; rc=$?
  ok 'one_line_fail $rc && grep -qF "$out" "$tmp/err" && ! grep -q missing.nrrd "$tmp/err"' \
     "render -o $out refused before loading ($(cat "$tmp/err"))"
done
"$umbra" render "$tmp/missing.nrrd" -o "$tmp/nowhere/out.png" 2> "$tmp/err"
ok 'grep -q "folder .*does not exist" "$tmp/err"' "a missing folder is named as such ($(cat "$tmp/err"))"
start=$(date +%s)
timeout 60 "$umbra" render "$tmp/v.raw" $r --size 4096x4096 --step 0.05 -o "$tmp/nowhere/big.png" 2> "$tmp/err"; rc=$?
end=$(date +%s)
ok 'one_line_fail $rc && [ $((end - start)) -le 1 ]' "a 4096^2 render into a missing folder fails at once ($((end - start)) s: $(cat "$tmp/err"))"
"$umbra" demo -o "$tmp/nowhere/demo.png" 2> "$tmp/err"; rc=$?
ok 'one_line_fail $rc && grep -q nowhere "$tmp/err"' "demo -o into a missing folder ($(cat "$tmp/err"))"
"$umbra" demo -o "$tmp/demo.tiff" 2> "$tmp/err"; rc=$?
ok 'one_line_fail $rc && grep -q "must end in .png or .pfm" "$tmp/err"' "demo -o with an unknown extension ($(cat "$tmp/err"))"
"$umbra" convert "$tmp/missing.nrrd" "$tmp/nowhere/v.nrrd" 2> "$tmp/err"; rc=$?
ok 'one_line_fail $rc && grep -q nowhere "$tmp/err" && ! grep -q missing.nrrd "$tmp/err"' "convert into a missing folder, before loading ($(cat "$tmp/err"))"
"$umbra" render "$tmp/missing.nrrd" -o "$tmp/out.png" --save-scene "$tmp/s.txt" 2> "$tmp/err"; rc=$?
ok 'one_line_fail $rc && grep -q "s.txt" "$tmp/err" && grep -q ".json" "$tmp/err" && [ ! -e "$tmp/s.txt" ]' "--save-scene must end in .json ($(cat "$tmp/err"))"
"$umbra" render "$tmp/missing.nrrd" -o "$tmp/out.png" --save-scene "$tmp/nowhere/s.json" 2> "$tmp/err"; rc=$?
ok 'one_line_fail $rc && grep -q "nowhere/s.json" "$tmp/err"' "--save-scene into a missing folder ($(cat "$tmp/err"))"
# Still fine: a new file, an upper-case extension, a relative name.
render -o "$tmp/ok.PNG" 2> "$tmp/err"
ok '[ -s "$tmp/ok.PNG" ]' "-o OK.PNG is written ($(cat "$tmp/err"))"
(cd "$tmp" && "$umbra" render v.raw $r --size 24x20 --quiet -o rel.pfm) 2> "$tmp/err"
ok '[ -s "$tmp/rel.pfm" ]' "-o rel.pfm in the current folder is written ($(cat "$tmp/err"))"

# 2. --up with --view AZ,EL (or the default view) is refused with the reason;
# with --view-dir it is honoured; --up 0,0,1 (the default) is accepted.
rm -f "$tmp/u.png"
render -o "$tmp/u.png" --view 30,20 --up 0,1,0 2> "$tmp/err"; rc=$?
ok 'one_line_fail $rc && grep -q -- "--view-dir" "$tmp/err" && [ ! -e "$tmp/u.png" ]' "--up with --view refused ($(cat "$tmp/err"))"
render -o "$tmp/u.png" --up 1,0,0 2> "$tmp/err"; rc=$?
ok 'one_line_fail $rc' "--up without --view-dir refused ($(cat "$tmp/err"))"
render -o "$tmp/a.png" --view 30,20 2> "$tmp/err"
render -o "$tmp/b.png" --view 30,20 --up 0,0,2 2> "$tmp/err"
ok 'cmp -s "$tmp/a.png" "$tmp/b.png"' "--up 0,0,2 with --view is the default image ($(cat "$tmp/err"))"
render -o "$tmp/c.png" --view-dir 0,1,0 --up 1,0,0 2> "$tmp/err"
render -o "$tmp/d.png" --view-dir 0,1,0 2> "$tmp/err"
ok '[ -s "$tmp/c.png" ] && ! cmp -s "$tmp/c.png" "$tmp/d.png"' "--up with --view-dir turns the image"
"$umbra" --help > "$tmp/help"
ok 'grep -A1 -- "--up X" "$tmp/help" | grep -q "refused with --view"' "--help says --up is refused with --view"
ok 'grep -- "--light-color" "$tmp/help" | grep -q "\[0,1\]" && grep -- "--background R" "$tmp/help" | grep -q "\[0,1\]"' \
   "--help gives the colour ranges"

# 3. Colours: every channel in [0, 1], on the command line and in scenes.
for o in --background --light-color; do
  for v in 2,0,0 0,1.5,0 0,0,-0.1; do
    rm -f "$tmp/o.png"
    render -o "$tmp/o.png" $o $v 2> "$tmp/err"; rc=$?
    ok 'one_line_fail $rc && grep -q -- "$o" "$tmp/err" && grep -q "between 0 and 1" "$tmp/err" && [ ! -e "$tmp/o.png" ]' \
       "$o $v refused ($(cat "$tmp/err"))"
  done
done
render -o "$tmp/o.png" --background 1,0.5,0 --light-color 0,1,1 2> "$tmp/err"
ok '[ -s "$tmp/o.png" ]' "colours in [0,1] accepted ($(cat "$tmp/err"))"
cat > "$tmp/bg.json" <<JSON
{"input": "v.raw", "raw": "3,2,2,uint8", "output": "bg.png", "background": [2, 0, 0]}
JSON
"$umbra" render --scene "$tmp/bg.json" 2> "$tmp/err"; rc=$?
ok 'one_line_fail $rc && grep -q "background" "$tmp/err" && [ ! -e "$tmp/bg.png" ]' "scene background 2,0,0 refused ($(cat "$tmp/err"))"
cat > "$tmp/lc.json" <<JSON
{"input": "v.raw", "raw": "3,2,2,uint8", "output": "lc.png", "light-color": [1, 1, 3]}
JSON
"$umbra" render --scene "$tmp/lc.json" 2> "$tmp/err"; rc=$?
ok 'one_line_fail $rc && grep -q "light-color" "$tmp/err" && [ ! -e "$tmp/lc.png" ]' "scene light-color 1,1,3 refused ($(cat "$tmp/err"))"

# 4. A missing TF file is "no such file"; a bare unknown name gets the hint.
render -o "$tmp/t.png" --tf "$tmp/none.json" 2> "$tmp/err"; rc=$?
ok 'one_line_fail $rc && grep -qi "no such file" "$tmp/err" && grep -q none.json "$tmp/err" && ! grep -q "neither" "$tmp/err"' \
   "--tf missing.json says no such file ($(cat "$tmp/err"))"
render -o "$tmp/t.png" --tf none.json 2> "$tmp/err"; rc=$?
ok 'one_line_fail $rc && grep -qi "no such file" "$tmp/err"' "--tf none.json (relative) says no such file ($(cat "$tmp/err"))"
render -o "$tmp/t.png" --tf ct-bonez 2> "$tmp/err"; rc=$?
ok 'one_line_fail $rc && grep -q "neither a transfer-function preset" "$tmp/err" && grep -q "umbra presets" "$tmp/err"' \
   "--tf ct-bonez gets the preset hint ($(cat "$tmp/err"))"
ok '! "$umbra" presets | awk "{print \$1}" | grep -q "[./]"' "no preset name has a '.' or '/' (so such a --tf is a path)"

echo "test_small: $((checks - fails))/$checks checks passed"
[ "$fails" -eq 0 ]
