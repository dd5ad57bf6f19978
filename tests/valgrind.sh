#!/bin/sh
# valgrind.sh [UMBRA] -- memcheck over one `umbra render` of each format on
# the smallest inputs (made here from scratch by fuzz/make_corpus.py's
# generators: a few voxels each), plus the demo: no invalid access, no
# uninitialised value used, no leak (--leak-check=full; definite and
# possible leaks are errors). UMBRA is a build without sanitizers (default
# build/umbra). Prints one line per input and "N passed, N failed"; exits 1
# if memcheck reported anything. VALGRIND_ARGS adds memcheck options (e.g.
# --track-origins=yes when chasing a report); VALGRIND_DEMO=1 adds the demo.
set -u
here=$(cd "$(dirname "$0")" && pwd)
umbra=${1:-$here/../build/umbra}
command -v valgrind >/dev/null || { echo "valgrind.sh: valgrind is not installed (apt-get install valgrind)" >&2; exit 2; }
[ -x "$umbra" ] || { echo "valgrind.sh: no $umbra (build first)" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
python3 - "$here/../fuzz" "$tmp" <<'PY' || exit 2
import os, sys
sys.path.insert(0, sys.argv[1])
import make_corpus as mc
out = sys.argv[2]
c = mc.Corpus(out + "/all")
for gen in (mc.nrrd, mc.mhd, mc.nifti, mc.vti, mc.vtk_legacy, mc.dicom, mc.tiff, mc.vvd, mc.dat):
    gen(c)
def copy(target, name, dest):
    with open(os.path.join(out, "all", target, name), "rb") as f:
        data = f.read()
    if b"\n--umbra-fuzz-next-file--\n" in data:       # a series or a stack: a folder of files
        os.makedirs(os.path.join(out, dest))
        ext = "dcm" if target == "dicom" else "tif"
        for i, part in enumerate(data.split(b"\n--umbra-fuzz-next-file--\n")):
            with open(os.path.join(out, dest, "%d.%s" % (i, ext)), "wb") as f:
                f.write(part)
        return
    with open(os.path.join(out, dest), "wb") as f:
        f.write(data)
# The fixed data files that the detached headers name (see fuzz/fuzz_common.h).
ramp = bytes(i % 256 for i in range(4096))
for name, data in (("d.raw", ramp), ("in.img", ramp), ("d.raw.gz", mc.gz(ramp))):
    with open(os.path.join(out, name), "wb") as f:
        f.write(data)
for k in range(8):
    with open(os.path.join(out, "s%d.raw" % k), "wb") as f:
        f.write(ramp[512 * k:512 * (k + 1)])
for target, name, dest in (
        ("nrrd", "gzip.nrrd", "gzip.nrrd"), ("nrrd", "detached-list.nhdr", "list.nhdr"),
        ("mhd", "compressed.mha", "zlib.mha"), ("mhd", "separate.mhd", "separate.mhd"),
        ("nifti", "n1-sform.nii", "sform.nii"), ("nifti", "n1-gzip.nii.gz", "gzip.nii.gz"),
        ("nifti", "n2-float64-big.nii", "n2-big.nii"),
        ("vti", "zlib-inline.vti", "zlib.vti"), ("vti", "two-pieces.vti", "pieces.vti"),
        ("vtk", "binary-int16.vtk", "binary.vtk"), ("vtk", "field.vtk", "field.vtk"),
        ("dicom", "series-3.dcms", "dicom-series"), ("dicom", "rle.dcm", "rle.dcm"),
        ("tiff", "lzw.tif", "lzw.tif"), ("tiff", "stack-3.tifs", "tiff-stack"),
        ("vvd", "uint16.vvd", "v.vvd"), ("dat", "inviwo.dat", "inviwo.dat")):
    copy(target, name, dest)
with open(os.path.join(out, "v.raw"), "wb") as f:
    f.write(bytes(range(24)))
PY
pass=0; fail=0
run() {
  name=$1; shift
  start=$(date +%s)
  rm -f "$tmp"/vg.*.log
  # --trace-children: DICOM series are read by a program of umbra's own
  # (umbra_dicom_reader), which memcheck then checks too (a log per pid;
  # its exit status does not reach umbra's once it has answered).
  if valgrind -q --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite,possible \
       --trace-children=yes ${VALGRIND_ARGS:-} --log-file="$tmp/vg.%p.log" \
       "$umbra" "$@" -o "$tmp/out.png" --size 24x16 --threads 2 --quiet > "$tmp/stdout" 2> "$tmp/stderr" &&
     ! grep -q . "$tmp"/vg.*.log; then           # -q: a log has lines only for errors
    pass=$((pass+1)); echo "ok   $name ($(( $(date +%s) - start )) s)"
  else
    fail=$((fail+1)); echo "FAIL $name (exit $?)"; cat "$tmp/stderr" "$tmp"/vg.*.log | head -40
  fi
}
run raw render "$tmp/v.raw" --raw 4,3,2,uint8
for f in gzip.nrrd list.nhdr zlib.mha separate.mhd sform.nii gzip.nii.gz n2-big.nii zlib.vti pieces.vti \
         binary.vtk field.vtk dicom-series rle.dcm lzw.tif tiff-stack v.vvd inviwo.dat; do
  run "$f" render "$tmp/$f"
done
run "lightvolume" render "$tmp/gzip.nrrd" --shadows lightvolume
run "raymarch" render "$tmp/gzip.nrrd" --shadows raymarch --shading phase --density-scale 5
# The demo's 160^3 cloud takes a minute under memcheck: only on request.
[ -n "${VALGRIND_DEMO:-}" ] && run "demo" demo
echo "valgrind: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
