#!/usr/bin/env python3
"""special_files.py UMBRA OUTDIR -- every reader against files that are not
regular files, and against data that changes while it is read.

    special_files.py UMBRA OUTDIR

The input itself, and every detached data file a header names (NRRD "data
file:" single, LIST and pattern; MetaImage ElementDataFile single and
LIST; the NIfTI .img beside its .hdr; VVD and DAT raw files; the entries of
a TIFF folder and of a DICOM folder), is pointed in turn at a FIFO, a
folder, /dev/zero (through a symbolic link) and the header itself. Each
`umbra info` must end within the timeout (a FIFO must never be opened for
reading: that waits for a writer forever), with exit status 1, nothing on
stdout and exactly one line on stderr that names the file and says what is
wrong. A header reading itself as its data is a valid, if odd, layout: it
must only fail cleanly when the header is too short for it.

Then the DICOM reader program is replaced (UMBRA_DICOM_READER) by stand-ins
that exit 1 or die of a signal without an answer: the one line must say
what the reader did and quote its last line on stderr.

Last, a data file is shrunk and regrown while `umbra info` reads it, many
times: every run must end with status 0 or 1 (never a signal, never a hang)
and, when it fails, with one line."""
import os
import shutil
import signal
import subprocess
import sys
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "fuzz"))
import make_corpus as mc  # noqa: E402

TIMEOUT = 20
FAILS = []
COUNT = [0]


def write(path, data):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data.encode() if isinstance(data, str) else data)


def special(path, kind, header=None):
    """Make path a FIFO, a folder, a link to /dev/zero, or the header."""
    os.makedirs(os.path.dirname(path), exist_ok=True)
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "folder":
        os.makedirs(path)
        write(os.path.join(path, "x"), b"")
    elif kind == "devzero":
        os.symlink("/dev/zero", path)
    elif kind == "self":
        os.symlink(os.path.basename(header), path)


EXPECT = {"fifo": "FIFO", "folder": "folder", "devzero": "character device", "self": "truncated"}


def run(argv, env=None):
    """(status, stdout, stderr), or status None after TIMEOUT seconds. The
    run has a process group of its own, killed whole on a timeout: a
    blocked DICOM reader (a child of umbra) must not outlive it."""
    p = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, start_new_session=True)
    try:
        out, err = p.communicate(timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        p.communicate()
        return None, b"", b""
    return p.returncode, out, err


def check(name, argv, named, expect, env=None):
    """One refusal: status 1, one line naming `named` and saying `expect`."""
    COUNT[0] += 1
    rc, out, err = run(argv, env)
    text = err.decode(errors="replace")
    lines = [line for line in text.split("\n") if line]
    why = []
    if rc is None:
        why.append("timed out after %d s (blocked?)" % TIMEOUT)
    else:
        if rc != 1:
            why.append("exit status %d (want 1)" % rc)
        if out:
            why.append("printed on stdout")
        if len(lines) != 1:
            why.append("%d lines on stderr (want 1)" % len(lines))
        if named not in text:
            why.append("the message does not name %s" % named)
        if expect and expect not in text:
            why.append("the message does not say '%s'" % expect)
    if why:
        FAILS.append("FAILED %s: %s\n  $ %s\n  %s" % (name, "; ".join(why), " ".join(argv), text.strip()))
    elif os.environ.get("UMBRA_SPECIAL_VERBOSE"):
        print("ok %s: %s" % (name, lines[0]))


# ------------------------------------------------------------------ the input itself

def input_cases(umbra, root):
    exts = ["nrrd", "nhdr", "mha", "mhd", "nii", "nii.gz", "hdr", "vti", "vtk", "tif", "vvd", "dat", "dcm", "xyz"]
    for kind in ("fifo", "devzero"):
        for ext in exts:
            p = os.path.join(root, "input", "%s.%s" % (kind, ext))
            special(p, kind)
            check("input %s .%s" % (kind, ext), [umbra, "info", p], p, EXPECT[kind])
        p = os.path.join(root, "input", "%s.raw" % kind)
        special(p, kind)
        check("input %s raw" % kind, [umbra, "info", p, "--raw", "2,2,2,uint8"], p, EXPECT[kind])
    # A folder is a DICOM series or a TIFF stack; with neither in it, or
    # named like a file format, it is refused.
    for ext in ("nrrd", "mha", "nii", "vtk", "vvd", "dat"):
        p = os.path.join(root, "input", "folder.%s" % ext)
        special(p, "folder")
        check("input folder .%s" % ext, [umbra, "info", p], p, "")


# ------------------------------------------------------------------ detached data

def nrrd_header(data_line):
    return "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 16 16 4\nencoding: raw\n%s\n" % data_line


def detached_cases(umbra, root):
    # Every volume is larger than its header, so that a header read as its
    # own data is too short for it.
    nii_hdr = mc.nifti1_header((16, 16, 4), "uint8", magic=b"ni1\0", vox_offset=0.0)
    for kind in ("fifo", "folder", "devzero", "self"):
        d = os.path.join(root, "detached", kind)
        expect = EXPECT[kind]
        # NRRD: one data file, one slice of a LIST, one file of a pattern.
        h = os.path.join(d, "single.nhdr")
        write(h, nrrd_header("data file: single.raw"))
        special(os.path.join(d, "single.raw"), kind, h)
        check("nrrd single %s" % kind, [umbra, "info", h], h, expect)
        h = os.path.join(d, "list.nhdr")
        write(h, nrrd_header("data file: LIST 2\nlist0.raw\nlist1.raw\nlist2.raw\nlist3.raw"))
        for k in (0, 2, 3):
            write(os.path.join(d, "list%d.raw" % k), bytes(256))
        special(os.path.join(d, "list1.raw"), kind, h)
        check("nrrd list %s" % kind, [umbra, "info", h], h, expect if kind != "self" else "")
        h = os.path.join(d, "pattern.nhdr")
        write(h, nrrd_header("data file: pat%d.raw 0 3 1 2"))
        for k in (0, 1, 3):
            write(os.path.join(d, "pat%d.raw" % k), bytes(256))
        special(os.path.join(d, "pat2.raw"), kind, h)
        check("nrrd pattern %s" % kind, [umbra, "info", h], h, expect if kind != "self" else "")
        h = os.path.join(d, "gzip.nhdr")
        write(h, nrrd_header("data file: gzip.raw.gz").replace("encoding: raw", "encoding: gzip"))
        special(os.path.join(d, "gzip.raw.gz"), kind, h)
        check("nrrd gzip %s" % kind, [umbra, "info", h], h, expect if kind != "self" else "")
        # MetaImage: one file, one of a LIST.
        h = os.path.join(d, "single.mhd")
        write(h, "NDims = 3\nDimSize = 16 16 4\nElementType = MET_UCHAR\nElementDataFile = msingle.raw\n")
        special(os.path.join(d, "msingle.raw"), kind, h)
        check("mhd single %s" % kind, [umbra, "info", h], h, expect)
        h = os.path.join(d, "list.mhd")
        write(h, "NDims = 3\nDimSize = 16 16 2\nElementType = MET_UCHAR\nElementDataFile = LIST\nm0.raw\nm1.raw\n")
        write(os.path.join(d, "m0.raw"), bytes(256))
        special(os.path.join(d, "m1.raw"), kind, h)
        check("mhd list %s" % kind, [umbra, "info", h], h, expect)
        # NIfTI pair: the .img beside the .hdr; and the .hdr beside a given .img.
        h = os.path.join(d, "pair.hdr")
        write(h, nii_hdr)
        special(os.path.join(d, "pair.img"), kind, h)
        check("nifti .img %s" % kind, [umbra, "info", h], h, expect)
        if kind != "self":
            img = os.path.join(d, "pair2.img")
            write(img, bytes(1024))
            special(os.path.join(d, "pair2.hdr"), kind, img)
            check("nifti .hdr %s" % kind, [umbra, "info", img], img, expect)
        # VVD and DAT: their raw file.
        h = os.path.join(d, "v.vvd")
        write(h, '<?xml version="1.0" ?>\n<VoreenData version="1"><Volumes><Volume>'
                 '<RawData filename="v.raw" format="uint8" x="16" y="16" z="4"/></Volume></Volumes></VoreenData>\n')
        special(os.path.join(d, "v.raw"), kind, h)
        check("vvd %s" % kind, [umbra, "info", h], h, expect)
        h = os.path.join(d, "d.dat")
        write(h, "ObjectFileName: d.raw\nResolution: 40 40 40\nFormat: UCHAR\n")
        special(os.path.join(d, "d.raw"), kind, h)
        check("dat %s" % kind, [umbra, "info", h], h, expect)
        if kind == "self":
            continue
        # A TIFF folder with one entry that is not a regular file.
        t = os.path.join(d, "tiffs")
        pg = {"width": 5, "height": 4, "tname": "uint8", "data": bytes(20)}
        write(os.path.join(t, "a.tif"), mc.tiff_file([pg]))
        write(os.path.join(t, "c.tif"), mc.tiff_file([pg]))
        special(os.path.join(t, "b.tif"), kind)
        check("tiff folder %s" % kind, [umbra, "info", t], os.path.join(t, "b.tif"), expect)
        # A DICOM folder whose only .dcm entry is not a regular file: such
        # entries are skipped, so the folder holds no DICOM files.
        g = os.path.join(d, "dicom")
        write(os.path.join(g, "readme.txt"), "not a slice\n")
        special(os.path.join(g, "a.dcm"), kind)
        check("dicom folder %s" % kind, [umbra, "info", g], g, "no DICOM files")


# ------------------------------------------------------------------ the DICOM reader's last words

def dicom_reader_cases(umbra, root):
    g = os.path.join(root, "dicom-reader")
    write(os.path.join(g, "a.dcm"), bytes(128) + b"DICM")
    stand_ins = {
        "exit1": ("#!/bin/sh\necho 'some noise' >&2\necho 'ERROR: AddressSanitizer: heap-buffer-overflow' >&2\n"
                  "echo 'SUMMARY: AddressSanitizer: heap-buffer-overflow gdcmFoo.cxx:12' >&2\necho '==1==ABORTING' >&2\nexit 1\n",
                  ["exited with status 1", "SUMMARY: AddressSanitizer: heap-buffer-overflow gdcmFoo.cxx:12"]),
        "silent": ("#!/bin/sh\nexit 3\n", ["exited with status 3"]),
        "segv": ("#!/bin/sh\necho 'last words' >&2\nkill -SEGV $$\n", ["signal 11", "last words"]),
    }
    for name, (script, expects) in stand_ins.items():
        exe = os.path.join(root, "reader-" + name)
        write(exe, script)
        os.chmod(exe, 0o755)
        env = dict(os.environ, UMBRA_DICOM_READER=exe)
        for expect in expects:
            check("dicom reader %s: %s" % (name, expect), [umbra, "info", g], g, expect, env=env)


# ------------------------------------------------------------------ a data file that shrinks while it is read

def shrink_cases(umbra, root):
    d = os.path.join(root, "shrink")
    n = 96
    body = bytes(range(256)) * (n * n * n // 256)
    vtk_head = ("# vtk DataFile Version 3.0\nx\nBINARY\nDATASET STRUCTURED_POINTS\nDIMENSIONS %d %d %d\n"
                "POINT_DATA %d\nSCALARS v unsigned_char\nLOOKUP_TABLE default\n" % (n, n, n, n ** 3)).encode()
    # (Not NIfTI: niftilib prints its own line on stderr when the file
    # shrinks under its read, which umbra cannot silence.)
    layouts = {
        "nhdr": ("s.nhdr", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: %d %d %d\nencoding: raw\ndata file: s.raw\n" % (n, n, n), "s.raw", body),
        "mhd": ("s.mhd", "NDims = 3\nDimSize = %d %d %d\nElementType = MET_UCHAR\nElementDataFile = m.raw\n" % (n, n, n), "m.raw", body),
        "dat": ("s.dat", "ObjectFileName: d.raw\nResolution: %d %d %d\nFormat: UCHAR\n" % (n, n, n), "d.raw", body),
        "vtk": ("s.vtk", None, "s.vtk", vtk_head + body),
    }
    for name, (header, text, data, full) in layouts.items():
        h = os.path.join(d, name, header)
        if text:
            write(h, text)
        target = os.path.join(d, name, data)
        write(target, full)
        stop = threading.Event()

        def churn(path=target, full=full):
            # Shrink the file in place (the same inode, as a writer that
            # truncates it would) and grow it back, over and over.
            while not stop.is_set():
                with open(path, "r+b") as f:
                    f.truncate(len(full) // 3)
                time.sleep(0.0005)
                with open(path, "r+b") as f:
                    f.seek(0)
                    f.write(full)
                time.sleep(0.0005)
        t = threading.Thread(target=churn)
        t.start()
        try:
            for i in range(40):
                COUNT[0] += 1
                rc, out, err = run([umbra, "info", h])
                lines = [line for line in err.decode(errors="replace").split("\n") if line]
                if rc is None or rc not in (0, 1) or (rc == 1 and len(lines) != 1):
                    FAILS.append("FAILED shrink %s run %d: %s\n  %s" % (
                        name, i, "timed out" if rc is None else "exit status %d, %d lines on stderr" % (rc, len(lines)),
                        err.decode(errors="replace").strip()))
                    break
        finally:
            stop.set()
            t.join()


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    umbra, root = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    if os.path.isdir(root):
        shutil.rmtree(root)
    os.makedirs(root)
    input_cases(umbra, root)
    detached_cases(umbra, root)
    dicom_reader_cases(umbra, root)
    shrink_cases(umbra, root)
    for f in FAILS:
        print(f)
    print("special files: %d passed, %d failed" % (COUNT[0] - len(FAILS), len(FAILS)))
    return 1 if FAILS else 0


if __name__ == "__main__":
    sys.exit(main())
