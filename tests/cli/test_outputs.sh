#!/bin/sh
# test_outputs.sh UMBRA -- where outputs may go (issue 26, item 6): every
# writer (images, --save-scene, convert's NRRD) replaces only a regular
# file, through a temporary file and a rename; a symlink is followed and
# its target written (the link stays, the temporary file is made beside the
# target); a FIFO, a device, a socket or a folder is refused with one line
# and left as it was.
case "$1" in /*) umbra="$1" ;; *) umbra="$(pwd)/$1" ;; esac
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0; checks=0
ok() { checks=$((checks+1)); if ! eval "$1"; then fails=$((fails+1)); echo "FAILED: $2" >&2; fi; }
one_line_fail() { [ "$1" -eq 1 ] && [ "$(wc -l < "$tmp/err")" -eq 1 ]; }
no_tmp() { [ -z "$(find "$tmp" -name '*.tmp*')" ]; }

printf '\000\001\002\003\004\005\006\007\010\011\012\013' > "$tmp/v.raw"
r="--raw 3,2,2,uint8"
render() { "$umbra" render "$tmp/v.raw" $r --size 24x20 --quiet "$@"; }
render -o "$tmp/ref.png"
render -o "$tmp/other.png" --view 90,0
cd "$tmp" || exit 1

# A FIFO as the image: refused, still a FIFO (it was replaced by a file).
mkfifo fifo.png
render -o fifo.png 2> err; rc=$?
ok 'one_line_fail $rc && grep -q "FIFO" err && grep -q "fifo.png" err' "-o FIFO refused with one line (status $rc: $(cat err))"
ok '[ -p fifo.png ]' "-o FIFO: the FIFO is still a FIFO"

# A folder as the image.
mkdir dir.png
render -o dir.png 2> err; rc=$?
ok 'one_line_fail $rc && grep -q "folder" err && [ -d dir.png ]' "-o folder refused, the folder kept ($(cat err))"

# A symlink to an existing image in another folder: the target gets the new
# image and keeps its mode, the link stays a link.
mkdir -p far/away
cp other.png far/away/target.png
chmod 640 far/away/target.png
ln -s far/away/target.png link.png
render -o link.png 2> err; rc=$?
ok '[ $rc -eq 0 ] && [ -L link.png ] && [ "$(readlink link.png)" = far/away/target.png ]' "-o symlink: the link stays a link (status $rc $(cat err))"
ok 'cmp -s far/away/target.png ref.png' "-o symlink: its target holds the new image"
ok '[ "$(stat -c %a far/away/target.png)" = 640 ]' "-o symlink: the target keeps its mode"

# A relative link in another folder, through a chain of two links.
mkdir -p links
ln -s ../far/away/target2.png links/hop.png
ln -s links/hop.png chain.png
render -o chain.png 2> err; rc=$?
ok '[ $rc -eq 0 ] && [ -L chain.png ] && [ -L links/hop.png ] && cmp -s far/away/target2.png ref.png' \
   "-o a chain of relative links to a new file creates the file at its end ($(cat err))"

# A dangling absolute link: the file is created where it points.
ln -s "$tmp/far/new.png" dangling.png
render -o dangling.png 2> err; rc=$?
ok '[ $rc -eq 0 ] && [ -L dangling.png ] && cmp -s far/new.png ref.png' "-o dangling symlink creates its target ($(cat err))"

# A link to a FIFO, a link loop.
ln -s fifo.png fifolink.png
render -o fifolink.png 2> err; rc=$?
ok 'one_line_fail $rc && grep -q FIFO err && [ -L fifolink.png ] && [ -p fifo.png ]' "-o link to a FIFO refused ($(cat err))"
ln -s loop2.png loop1.png; ln -s loop1.png loop2.png
render -o loop1.png 2> err; rc=$?
ok 'one_line_fail $rc && [ -L loop1.png ]' "-o a symlink loop refused with one line ($(cat err))"

# --save-scene: a FIFO refused (the render does not start), a link followed.
mkfifo fifo.json
render -o s.png --save-scene fifo.json 2> err; rc=$?
ok 'one_line_fail $rc && grep -q "fifo.json" err && [ -p fifo.json ] && [ ! -e s.png ]' "--save-scene FIFO refused ($(cat err))"
fifo_refused=0
[ $rc -eq 1 ] && [ -p fifo.json ] && fifo_refused=1
mkdir -p scenes
echo '{}' > scenes/real.json
ln -s scenes/real.json scene_link.json
render -o s.png --save-scene scene_link.json 2> err; rc=$?
ok '[ $rc -eq 0 ] && [ -L scene_link.json ] && grep -q "\"size\"" scenes/real.json' "--save-scene through a symlink writes its target ($(cat err))"

# Devices: only once a FIFO is known to be refused (the code before this
# rule, run as root, replaced /dev/full with a regular file).
for dev in /dev/full /dev/null; do
  if [ $fifo_refused -eq 1 ] && [ -c "$dev" ]; then
    render -o s.png --save-scene "$dev" 2> err; rc2=$?
    ok 'one_line_fail $rc2 && grep -q "character device" err' "--save-scene $dev refused ($(cat err))"
    ok '[ -c "$dev" ]' "$dev is still a character device"
  else
    ok 'false' "--save-scene $dev not tried: FIFOs are not refused"
  fi
done

# convert's NRRD output goes through the same writer.
mkfifo fifo.nrrd
"$umbra" convert "$tmp/v.raw" fifo.nrrd $r 2> err; rc=$?
ok 'one_line_fail $rc && [ -p fifo.nrrd ]' "convert onto a FIFO refused ($(cat err))"
ln -s far/vol.nrrd vlink.nrrd
"$umbra" convert "$tmp/v.raw" vlink.nrrd $r 2> err; rc=$?
ok '[ $rc -eq 0 ] && [ -L vlink.nrrd ] && [ "$("$umbra" probe far/vol.nrrd 2 1 1)" = 11 ]' "convert through a symlink writes its target ($(cat err))"

ok 'no_tmp' "no temporary file left anywhere ($(find "$tmp" -name '*.tmp*'))"
echo "test_outputs: $checks checks, $fails failed"
[ $fails -eq 0 ]
