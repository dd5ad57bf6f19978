#!/bin/sh
# repro.sh UMBRA DATA: the dataset headsq_quarter with quarter.nhdr replaced by this folder's copy.
set -u
here=$(cd "$(dirname "$0")" && pwd)
w=$(mktemp -d)
for x in "$2/headsq_quarter"/*; do ln -s "$x" "$w/"; done
rm -f "$w/quarter.nhdr"; cp "$here/quarter.nhdr" "$w/"
"$1" info "$w/quarter.nhdr"
"$1" render "$w/quarter.nhdr" -o out.png --size 32x32 --threads 1
rm -rf "$w"
