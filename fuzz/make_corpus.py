#!/usr/bin/env python3
"""make_corpus.py OUTDIR -- the seed corpus of every fuzz target, generated
from scratch: small valid files of every variant each format has (no copy
of ../shared/data), written to OUTDIR/<target>/. Detached headers name the
fixed data files that fuzz/fuzz_common.c makes in the fuzzer's scratch
folder: d.raw (4096 bytes 0,1,..,255,0,..), d.raw.gz, s0.raw..s7.raw (512
bytes each) and in.img (4096 bytes). Deterministic: the same files every
run (gzip without a time stamp)."""
import bz2
import base64
import gzip
import io
import os
import shutil
import struct
import sys
import zlib

NEXT_FILE = b"\n--umbra-fuzz-next-file--\n"   # fuzz_common.h FUZZ_NEXT_FILE

# name, struct code, bytes, numpy-like kind
TYPES = [
    ("uint8", "B", 1), ("int8", "b", 1), ("uint16", "H", 2), ("int16", "h", 2),
    ("uint32", "I", 4), ("int32", "i", 4), ("float32", "f", 4), ("float64", "d", 8),
]
TYPE_INDEX = {t[0]: i for i, t in enumerate(TYPES)}


def values(n, tname):
    """n test values of a type: a ramp with negatives where the type has them."""
    out = []
    for i in range(n):
        v = (i * 7) % 23
        if tname.startswith("int") or tname.startswith("float"):
            v -= 11
        if tname.startswith("float"):
            v = v * 0.5
        out.append(v)
    return out


def pack(vals, tname, big=False):
    code = dict((t[0], t[1]) for t in TYPES)[tname]
    return struct.pack((">" if big else "<") + code * len(vals), *vals)


def gz(data):
    buf = io.BytesIO()
    with gzip.GzipFile(fileobj=buf, mode="wb", mtime=0) as f:
        f.write(data)
    return buf.getvalue()


class Corpus:
    def __init__(self, root):
        self.root = root
        self.count = 0

    def add(self, target, name, data):
        d = os.path.join(self.root, target)
        os.makedirs(d, exist_ok=True)
        if isinstance(data, str):
            data = data.encode()
        with open(os.path.join(d, name), "wb") as f:
            f.write(data)
        self.count += 1


# ---------------------------------------------------------------- raw

def raw(c):
    for ti, (tname, _, size) in enumerate(TYPES):
        for big in (0, 1):
            dims = (3, 2, 2)
            body = pack(values(12, tname), tname, bool(big))
            c.add("raw", "%s-%s" % (tname, "big" if big else "little"),
                  bytes(dims) + bytes([ti | (big << 4)]) + body)
    c.add("raw", "one-voxel", bytes([1, 1, 1, 0]) + b"\x07")
    c.add("raw", "spacing-origin", bytes([2, 2, 2, 0 | 32 | 64]) + bytes(range(8)))
    c.add("raw", "extra-bytes", bytes([2, 2, 1, 2]) + bytes(range(12)))
    c.add("raw", "flat-16x16", bytes([16, 16, 1, 0]) + bytes(range(256)))


# ---------------------------------------------------------------- NRRD

NRRD_TYPES = {"uint8": "uchar", "int8": "signed char", "uint16": "ushort", "int16": "short",
              "uint32": "uint", "int32": "int", "float32": "float", "float64": "double"}


def type_orders(names):
    """(type name, big-endian) for every type of names in both byte orders,
    one for the one-byte types."""
    for tname in names:
        for big in (False, True):
            if not (big and TYPES[TYPE_INDEX[tname]][2] == 1):
                yield tname, big


def nrrd(c):
    sizes = (3, 2, 2)
    n = 12
    for tname, big in type_orders(NRRD_TYPES):
        hdr = "NRRD0004\ntype: %s\ndimension: 3\nsizes: 3 2 2\nencoding: raw\n" % NRRD_TYPES[tname]
        if TYPES[TYPE_INDEX[tname]][2] > 1:
            hdr += "endian: %s\n" % ("big" if big else "little")
        c.add("nrrd", "raw-%s-%s.nrrd" % (tname, "big" if big else "little"),
              hdr.encode() + b"\n" + pack(values(n, tname), tname, big))
    body = pack(values(n, "int16"), "int16")
    base = "NRRD0004\ntype: short\ndimension: 3\nsizes: 3 2 2\nendian: little\n"
    c.add("nrrd", "gzip.nrrd", (base + "encoding: gzip\n\n").encode() + gz(body))
    c.add("nrrd", "bzip2.nrrd", (base + "encoding: bzip2\n\n").encode() + bz2.compress(body))
    c.add("nrrd", "ascii.nrrd", base + "encoding: ascii\n\n" + " ".join(str(v) for v in values(n, "int16")) + "\n")
    c.add("nrrd", "hex.nrrd", base + "encoding: hex\n\n" + body.hex() + "\n")
    c.add("nrrd", "text-alias.nrrd", base + "encoding: text\n\n" + "\n".join(str(v) for v in values(n, "int16")) + "\n")
    c.add("nrrd", "space.nrrd", (
        "NRRD0005\n# a comment\ntype: float\ndimension: 3\nspace: left-posterior-superior\n"
        "sizes: 3 2 2\nspace directions: (0.5,0,0) (0,0.5,0) (0,0,2)\nkinds: domain domain domain\n"
        "endian: little\nencoding: raw\nspace origin: (-10,20.5,3)\nmeasurement frame: (1,0,0) (0,1,0) (0,0,1)\n"
        "patient:=someone\n\n").encode() + pack(values(n, "float32"), "float32"))
    c.add("nrrd", "spacings.nrrd", (
        "NRRD0003\ntype: uchar\ndimension: 3\nsizes: 3 2 2\nspacings: 1.5 2 NaN\naxis mins: 0 0 0\n"
        "centers: cell cell node\nlabels: \"x\" \"y\" \"z\"\nunits: \"mm\" \"mm\" \"mm\"\nencoding: raw\n\n").encode()
        + bytes(range(12)))
    c.add("nrrd", "2d.nrrd", "NRRD0004\ntype: uint8\ndimension: 2\nsizes: 4 3\nencoding: raw\n\n".encode() + bytes(range(12)))
    c.add("nrrd", "2d-space.nrrd", (
        "NRRD0004\ntype: uint8\ndimension: 2\nspace dimension: 3\nsizes: 4 3\n"
        "space directions: (1,0,0) (0,0,1)\nspace origin: (0,0,0)\nencoding: raw\n\n").encode() + bytes(range(12)))
    # Components (fuzz_load reads them with --component): first and last axis, no kinds, gzip.
    c.add("nrrd", "vector-first.nrrd", (
        "NRRD0004\ntype: short\ndimension: 4\nsizes: 3 3 2 2\nkinds: vector domain domain domain\n"
        "space: right-anterior-superior\nspace directions: none (1,0,0) (0,1,0) (0,0,1)\nendian: little\n"
        "encoding: raw\n\n").encode() + pack(values(3 * n, "int16"), "int16"))
    c.add("nrrd", "rgb-last.nrrd", ("NRRD0004\ntype: uchar\ndimension: 4\nsizes: 3 2 2 3\n"
                                    "kinds: domain domain domain RGB-color\nencoding: raw\n\n").encode() + bytes(range(36)))
    c.add("nrrd", "nokinds-gzip.nrrd", ("NRRD0004\ntype: float\ndimension: 4\nsizes: 2 3 2 2\nendian: little\n"
                                        "encoding: gzip\n\n").encode() + gz(pack(values(2 * n, "float32"), "float32")))
    c.add("nrrd", "rgba-slice.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 3 2\nkinds: RGBA-color domain domain\n"
          "encoding: raw\n\n".encode() + bytes(range(24)))
    c.add("nrrd", "crlf.nrrd", b"NRRD0004\r\ntype: uint8\r\ndimension: 3\r\nsizes: 2 2 2\r\nencoding: raw\r\n\r\n" + bytes(range(8)))
    c.add("nrrd", "old-version.nrrd", "NRRD0001\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n".encode() + bytes(range(8)))
    c.add("nrrd", "lineskip-byteskip.nrrd", (
        "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\nline skip: 1\nbyte skip: 2\n\n"
        "junk line\nXX").encode() + bytes(range(8)))
    # Detached headers over the fixed data files.
    c.add("nrrd", "detached.nhdr", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 16 16 16\nencoding: raw\ndata file: d.raw\n")
    c.add("nrrd", "detached-skip.nhdr", "NRRD0004\ntype: uint16\ndimension: 3\nsizes: 8 8 8\nendian: big\nencoding: raw\nbyte skip: 1024\ndatafile: ./d.raw\n")
    c.add("nrrd", "detached-tail.nhdr", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 8 8 8\nencoding: raw\nbyte skip: -1\ndata file: d.raw\n")
    c.add("nrrd", "detached-gzip.nhdr", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 16 16 16\nencoding: gzip\ndata file: d.raw.gz\n")
    c.add("nrrd", "detached-list.nhdr", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 16 32 3\nencoding: raw\ndata file: LIST\ns0.raw\ns1.raw\ns2.raw\n")
    c.add("nrrd", "detached-list-dim.nhdr", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 16 32 2\nencoding: raw\ndata file: LIST 2\ns0.raw\ns1.raw\n")
    c.add("nrrd", "detached-pattern.nhdr", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 16 32 4\nencoding: raw\ndata file: s%d.raw 0 3 1\n")
    c.add("nrrd", "detached-pattern-down.nhdr", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 16 32 4\nencoding: raw\ndata file: s%01d.raw 6 0 -2 2\n")


# ---------------------------------------------------------------- MetaImage

MET = {"uint8": "MET_UCHAR", "int8": "MET_CHAR", "uint16": "MET_USHORT", "int16": "MET_SHORT",
       "uint32": "MET_UINT", "int32": "MET_INT", "float32": "MET_FLOAT", "float64": "MET_DOUBLE"}


def mhd(c):
    n = 12
    for tname, big in type_orders(MET):
        met = MET[tname]
        hdr = ("ObjectType = Image\nNDims = 3\nDimSize = 3 2 2\nElementType = %s\n"
               "BinaryData = True\nBinaryDataByteOrderMSB = %s\nElementDataFile = LOCAL\n") % (met, "True" if big else "False")
        c.add("mhd", "local-%s-%s.mha" % (tname, "big" if big else "little"), hdr.encode() + pack(values(n, tname), tname, big))
    body = pack(values(n, "int16"), "int16")
    packed = zlib.compress(body)
    c.add("mhd", "compressed.mha", ("ObjectType = Image\nNDims = 3\nDimSize = 3 2 2\nElementType = MET_SHORT\n"
                                    "CompressedData = True\nCompressedDataSize = %d\nElementDataFile = LOCAL\n" % len(packed)).encode() + packed)
    c.add("mhd", "compressed-nosize.mha", b"NDims = 3\nDimSize = 3 2 2\nElementType = MET_SHORT\nCompressedData = True\nElementDataFile = LOCAL\n" + packed)
    c.add("mhd", "frame.mha", ("ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
                               "CompressedData = False\nTransformMatrix = 0 1 0 -1 0 0 0 0 1\nOffset = -1.5 2 30\n"
                               "CenterOfRotation = 0 0 0\nAnatomicalOrientation = RAI\nElementSpacing = 0.5 0.75 2\n"
                               "ElementNumberOfChannels = 1\nDimSize = 3 2 2\nElementType = MET_FLOAT\n"
                               "ElementDataFile = LOCAL\n").encode() + pack(values(n, "float32"), "float32"))
    c.add("mhd", "aliases.mha", b"NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementSize = 1 1 1\nPosition = 1 2 3\n"
                                b"Orientation = 1 0 0 0 1 0 0 0 1\nElementByteOrderMSB = False\nElementDataFile = LOCAL\n" + bytes(range(8)))
    c.add("mhd", "2d.mha", b"NDims = 2\nDimSize = 4 3\nElementType = MET_UCHAR\nElementSpacing = 1 2\nOffset = 0 0\n"
                           b"TransformMatrix = 1 0 0 1\nElementDataFile = LOCAL\n" + bytes(range(12)))
    c.add("mhd", "crlf.mha", b"NDims = 3\r\nDimSize = 2 2 2\r\nElementType = MET_UCHAR\r\nElementDataFile = LOCAL\r\n" + bytes(range(8)))
    c.add("mhd", "headersize.mha", b"NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nHeaderSize = 90\nElementDataFile = LOCAL\n" + bytes(200))
    c.add("mhd", "long-types.mha", b"NDims = 3\nDimSize = 2 2 1\nElementType = MET_LONG\nElementDataFile = LOCAL\n" + bytes(16))
    # Separate data files.
    c.add("mhd", "separate.mhd", "ObjectType = Image\nNDims = 3\nDimSize = 16 16 16\nElementType = MET_UCHAR\nElementDataFile = d.raw\n")
    c.add("mhd", "separate-headersize.mhd", "NDims = 3\nDimSize = 8 8 8\nElementType = MET_USHORT\nHeaderSize = 1024\nBinaryDataByteOrderMSB = True\nElementDataFile = d.raw\n")
    c.add("mhd", "separate-tail.mhd", "NDims = 3\nDimSize = 8 8 4\nElementType = MET_UCHAR\nHeaderSize = -1\nElementDataFile = d.raw\n")
    c.add("mhd", "separate-gzip.mhd", "NDims = 3\nDimSize = 16 16 16\nElementType = MET_UCHAR\nCompressedData = True\nElementDataFile = d.raw.gz\n")
    c.add("mhd", "list.mhd", "NDims = 3\nDimSize = 16 32 3\nElementType = MET_UCHAR\nElementDataFile = LIST\ns0.raw\ns1.raw\n s2.raw \n")
    c.add("mhd", "list-2d.mhd", "NDims = 3\nDimSize = 16 16 4\nElementType = MET_UCHAR\nElementDataFile = LIST 2D\ns0.raw\ns1.raw\n")
    c.add("mhd", "pattern.mhd", "NDims = 3\nDimSize = 16 32 4\nElementType = MET_UCHAR\nElementDataFile = s%d.raw 0 3 1\n")
    c.add("mhd", "pattern-step.mhd", "NDims = 3\nDimSize = 16 32 2\nElementType = MET_UCHAR\nElementDataFile = s%01d.raw 4 0 -4 2\n")


# ---------------------------------------------------------------- NIfTI

NIFTI_DT = {"uint8": 2, "int16": 4, "int32": 8, "float32": 16, "float64": 64, "int8": 256, "uint16": 512, "uint32": 768}


def nifti1_header(dims, tname, big=False, magic=b"n+1\0", vox_offset=352.0, slope=0.0, inter=0.0,
                  qform=0, sform=0, pixdim=(1, 1, 1)):
    e = ">" if big else "<"
    h = bytearray(348)
    struct.pack_into(e + "i", h, 0, 348)
    d = [len(dims)] + list(dims) + [1] * (7 - len(dims))
    struct.pack_into(e + "8h", h, 40, *d)
    size = TYPES[TYPE_INDEX[tname]][2]
    struct.pack_into(e + "hh", h, 70, NIFTI_DT[tname], 8 * size)
    struct.pack_into(e + "8f", h, 76, 1.0, pixdim[0], pixdim[1], pixdim[2], 1, 1, 1, 1)
    struct.pack_into(e + "fff", h, 108, vox_offset, slope, inter)
    h[123] = 2 | 8          # xyzt_units: mm, s
    struct.pack_into(e + "hh", h, 252, qform, sform)
    # quaternion for a 90 degree rotation about z, offsets
    struct.pack_into(e + "6f", h, 256, 0.0, 0.0, 0.70710678, -10.0, 20.0, 30.0)
    struct.pack_into(e + "4f", h, 280, 0.0, -2.0, 0.0, 5.0)
    struct.pack_into(e + "4f", h, 296, 2.0, 0.0, 0.0, 6.0)
    struct.pack_into(e + "4f", h, 312, 0.0, 0.0, 3.0, 7.0)
    h[148:148 + 9] = b"umbra fuzz"[:9]
    h[344:348] = magic
    return bytes(h)


def nifti2_header(dims, tname, big=False, vox_offset=544, slope=0.0, inter=0.0, qform=0, sform=0):
    e = ">" if big else "<"
    h = bytearray(540)
    struct.pack_into(e + "i", h, 0, 540)
    h[4:12] = b"n+2\0\r\n\x1a\n"
    size = TYPES[TYPE_INDEX[tname]][2]
    struct.pack_into(e + "hh", h, 12, NIFTI_DT[tname], 8 * size)
    d = [len(dims)] + list(dims) + [1] * (7 - len(dims))
    struct.pack_into(e + "8q", h, 16, *d)
    struct.pack_into(e + "8d", h, 104, 1.0, 0.5, 0.75, 2.0, 1, 1, 1, 1)
    struct.pack_into(e + "q", h, 168, vox_offset)
    struct.pack_into(e + "dd", h, 176, slope, inter)
    struct.pack_into(e + "ii", h, 344, qform, sform)
    struct.pack_into(e + "6d", h, 352, 0.0, 0.0, 0.0, 1.0, 2.0, 3.0)
    struct.pack_into(e + "4d", h, 400, 1.0, 0.0, 0.0, -5.0)
    struct.pack_into(e + "4d", h, 432, 0.0, 1.0, 0.0, -6.0)
    struct.pack_into(e + "4d", h, 464, 0.0, 0.0, 1.0, -7.0)
    struct.pack_into(e + "i", h, 500, 2 | 8)
    return bytes(h)


def nifti(c):
    dims = (3, 2, 2)
    n = 12
    for tname, big in type_orders(NIFTI_DT):
        tag = "%s-%s" % (tname, "big" if big else "little")
        c.add("nifti", "n1-%s.nii" % tag, nifti1_header(dims, tname, big) + b"\0" * 4 + pack(values(n, tname), tname, big))
    body = pack(values(n, "int16"), "int16")
    c.add("nifti", "n1-scaled.nii", nifti1_header(dims, "int16", slope=2.0, inter=-1.0) + b"\0" * 4 + body)
    c.add("nifti", "n1-slope1.nii", nifti1_header(dims, "int16", slope=1.0, inter=0.0) + b"\0" * 4 + body)
    c.add("nifti", "n1-qform.nii", nifti1_header(dims, "int16", qform=1, pixdim=(0.5, 1, 2)) + b"\0" * 4 + body)
    c.add("nifti", "n1-sform.nii", nifti1_header(dims, "int16", qform=1, sform=2) + b"\0" * 4 + body)
    c.add("nifti", "n1-pixdim0.nii", nifti1_header(dims, "int16", pixdim=(0, -1, 1)) + b"\0" * 4 + body)
    c.add("nifti", "n1-4d.nii", nifti1_header((3, 2, 2, 2), "int16") + b"\0" * 4 + body + body)
    # Components: a 5th dimension (planar), RGB24 and RGBA32 (interleaved).
    vec = nifti1_header((3, 2, 2, 1, 3), "float32") + b"\0" * 4 + pack(values(3 * n, "float32"), "float32")
    c.add("nifti", "n1-vector.nii", vec[:30] + struct.pack("<h", 1007) + vec[32:])      # intent_code vector
    rgb = bytearray(nifti1_header(dims, "uint8"))
    struct.pack_into("<hh", rgb, 70, 128, 24)
    c.add("nifti", "n1-rgb24.nii", bytes(rgb) + b"\0" * 4 + bytes(range(36)))
    struct.pack_into("<hh", rgb, 70, 2304, 32)
    c.add("nifti", "n1-rgba32.nii.gz", gz(bytes(rgb) + b"\0" * 4 + bytes(range(48))))
    c.add("nifti", "n1-2d.nii", nifti1_header((4, 3), "uint8") + b"\0" * 4 + bytes(range(12)))
    # An extension (esize 16, ecode 6 = comment) before the data at 368.
    ext = b"\x01\0\0\0" + struct.pack("<ii", 16, 6) + b"umbra\0\0\0"
    c.add("nifti", "n1-extension.nii", nifti1_header(dims, "int16", vox_offset=368.0) + ext + body)
    c.add("nifti", "n1-gzip.nii.gz", gz(nifti1_header(dims, "int16", qform=1) + b"\0" * 4 + body))
    c.add("nifti", "n1-pair.hdr", nifti1_header((4, 4, 4), "uint8", magic=b"ni1\0", vox_offset=0.0))
    c.add("nifti", "n1-pair-offset.hdr", nifti1_header((8, 8, 8), "int16", magic=b"ni1\0", vox_offset=1024.0, sform=1))
    c.add("nifti", "analyze.hdr", nifti1_header((4, 4, 2), "uint8", magic=b"\0\0\0\0", vox_offset=0.0))
    for tname in ("uint8", "int16", "float64"):
        for big in (False, True):
            c.add("nifti", "n2-%s-%s.nii" % (tname, "big" if big else "little"),
                  nifti2_header(dims, tname, big) + b"\0" * 4 + pack(values(n, tname), tname, big))
    c.add("nifti", "n2-sform-scaled.nii", nifti2_header(dims, "int16", slope=0.5, inter=3, qform=1, sform=1) + b"\0" * 4 + body)
    c.add("nifti", "n2-gzip.nii.gz", gz(nifti2_header(dims, "int16") + b"\0" * 4 + body))


# ---------------------------------------------------------------- VTK XML .vti

VTK_T = {"uint8": "UInt8", "int8": "Int8", "uint16": "UInt16", "int16": "Int16",
         "uint32": "UInt32", "int32": "Int32", "float32": "Float32", "float64": "Float64"}


def vti_doc(body, extent="0 2 0 1 0 1", big=False, header64=False, compressor=None, extra="", appended=b""):
    attrs = 'type="ImageData" version="1.0" byte_order="%s"' % ("BigEndian" if big else "LittleEndian")
    if header64:
        attrs += ' header_type="UInt64"'
    if compressor:
        attrs += ' compressor="%s"' % compressor
    doc = ('<?xml version="1.0"?>\n<VTKFile %s>\n  <ImageData WholeExtent="%s" Origin="0 0 0" Spacing="1 1 1"%s>\n'
           % (attrs, extent, extra)) + body + "  </ImageData>\n"
    doc = doc.encode()
    if appended:
        doc += appended
    return doc + b"</VTKFile>\n"


def vti_blocks(data, block, big=False, header64=False):
    """VTK's zlib layout: header [nblocks, block size, last size, csizes...] and the blocks."""
    chunks = [data[i:i + block] for i in range(0, len(data), block)] or [b""]
    comp = [zlib.compress(ch) for ch in chunks]
    last = len(chunks[-1]) if len(chunks[-1]) != block else 0
    w = (">" if big else "<") + ("Q" if header64 else "I")
    hdr = struct.pack(w, len(chunks)) + struct.pack(w, block) + struct.pack(w, last)
    hdr += b"".join(struct.pack(w, len(x)) for x in comp)
    return hdr, b"".join(comp)


def vti(c):
    n = 12
    # Components (fuzz_load reads them with --component): ascii and appended raw.
    vec = pack(values(3 * n, "float32"), "float32")
    piece = ('    <Piece Extent="0 2 0 1 0 1">\n      <PointData>\n'
             '        <DataArray type="Float32" Name="v" NumberOfComponents="3" format="%s"%s</DataArray>\n'
             '      </PointData>\n    </Piece>\n')
    c.add("vti", "vector-ascii.vti", vti_doc(piece % ("ascii", ">" + " ".join(str(v) for v in values(3 * n, "float32")))))
    c.add("vti", "vector-appended.vti", vti_doc(piece.replace("</DataArray>", "") % ("appended", ' offset="0"/>'),
                                                appended=b'  <AppendedData encoding="raw">_' + struct.pack("<I", len(vec)) +
                                                vec + b"\n  </AppendedData>\n"))
    for tname, vt in VTK_T.items():
        vals = values(n, tname)
        txt = " ".join(repr(v) if isinstance(v, float) else str(v) for v in vals)
        piece = ('    <Piece Extent="0 2 0 1 0 1">\n      <PointData Scalars="v">\n'
                 '        <DataArray type="%s" Name="v" format="ascii">%s</DataArray>\n'
                 '      </PointData>\n    </Piece>\n') % (vt, txt)
        c.add("vti", "ascii-%s.vti" % tname, vti_doc(piece))
        for big in (False, True):
            for h64 in (False, True):
                raw = pack(vals, tname, big)
                w = (">" if big else "<") + ("Q" if h64 else "I")
                b64 = base64.b64encode(struct.pack(w, len(raw)) + raw).decode()
                piece = ('    <Piece Extent="0 2 0 1 0 1">\n      <PointData Scalars="v">\n'
                         '        <DataArray type="%s" Name="v" format="binary">\n          %s\n        </DataArray>\n'
                         '      </PointData>\n    </Piece>\n') % (vt, b64)
                c.add("vti", "binary-%s-%s%s.vti" % (tname, "big" if big else "little", "-h64" if h64 else ""),
                      vti_doc(piece, big=big, header64=h64))
    vals = values(n, "int16")
    raw = pack(vals, "int16")
    # Appended raw and base64, two arrays, the second active.
    other = pack(values(n, "float32"), "float32")
    app = struct.pack("<I", len(raw)) + raw
    off2 = len(app)
    app += struct.pack("<I", len(other)) + other
    piece = ('    <Piece Extent="0 2 0 1 0 1">\n      <PointData Scalars="f">\n'
             '        <DataArray type="Int16" Name="s" format="appended" offset="0"/>\n'
             '        <DataArray type="Float32" Name="f" format="appended" offset="%d"/>\n'
             '      </PointData>\n    </Piece>\n') % off2
    c.add("vti", "appended-raw.vti", vti_doc(piece, appended=b'  <AppendedData encoding="raw">\n   _' + app + b"\n  </AppendedData>\n"))
    a1 = base64.b64encode(struct.pack("<I", len(raw)) + raw)
    a2 = base64.b64encode(struct.pack("<I", len(other)) + other)
    piece = ('    <Piece Extent="0 2 0 1 0 1">\n      <PointData>\n'
             '        <DataArray type="Int16" Name="s" format="appended" offset="0"/>\n'
             '        <DataArray type="Float32" Name="f" format="appended" offset="%d"/>\n'
             '      </PointData>\n    </Piece>\n') % len(a1)
    c.add("vti", "appended-base64.vti", vti_doc(piece, appended=b'  <AppendedData encoding="base64">\n   _' + a1 + a2 + b"\n  </AppendedData>\n"))
    # zlib: inline (header and blocks encoded separately, as VTK does), appended raw, several blocks.
    big = pack(values(64, "uint16"), "uint16")       # 4x4x4
    for h64 in (False, True):
        hdr, blocks = vti_blocks(big, 40, header64=h64)
        piece = ('    <Piece Extent="0 3 0 3 0 3">\n      <PointData Scalars="u">\n'
                 '        <DataArray type="UInt16" Name="u" format="binary">%s%s</DataArray>\n'
                 '      </PointData>\n    </Piece>\n') % (base64.b64encode(hdr).decode(), base64.b64encode(blocks).decode())
        c.add("vti", "zlib-inline%s.vti" % ("-h64" if h64 else ""), vti_doc(piece, "0 3 0 3 0 3", header64=h64, compressor="vtkZLibDataCompressor"))
        piece = ('    <Piece Extent="0 3 0 3 0 3">\n      <PointData Scalars="u">\n'
                 '        <DataArray type="UInt16" Name="u" format="appended" offset="0"/>\n'
                 '      </PointData>\n    </Piece>\n')
        c.add("vti", "zlib-appended%s.vti" % ("-h64" if h64 else ""),
              vti_doc(piece, "0 3 0 3 0 3", header64=h64, compressor="vtkZLibDataCompressor",
                      appended=b'  <AppendedData encoding="raw">_' + hdr + blocks + b"\n  </AppendedData>\n"))
    hdr, blocks = vti_blocks(big, 128)
    piece = ('    <Piece Extent="0 3 0 3 0 3">\n      <PointData Scalars="u">\n'
             '        <DataArray type="UInt16" Name="u" format="binary">%s</DataArray>\n'
             '      </PointData>\n    </Piece>\n') % base64.b64encode(hdr + blocks).decode()
    c.add("vti", "zlib-one-stream.vti", vti_doc(piece, "0 3 0 3 0 3", compressor="vtkZLibDataCompressor"))
    # Two pieces, cell data, direction, a 3-component array beside.
    def asc(vals):
        return " ".join(str(v) for v in vals)
    pieces = ""
    for z in (0, 1):
        pieces += ('    <Piece Extent="0 2 0 1 %d %d">\n      <PointData Scalars="v">\n'
                   '        <DataArray type="UInt8" Name="v" format="ascii">%s</DataArray>\n'
                   '        <DataArray type="Float32" Name="vec" NumberOfComponents="3" format="ascii">%s</DataArray>\n'
                   '      </PointData>\n      <CellData></CellData>\n    </Piece>\n') % (z, z, asc(range(z * 6, z * 6 + 6)), asc([0.5] * 18))
    c.add("vti", "two-pieces.vti", vti_doc(pieces, extent="0 2 0 1 0 1", extra=' Direction="0 1 0 -1 0 0 0 0 1"'))
    piece = ('    <Piece Extent="0 3 0 2 0 1">\n      <CellData Scalars="c">\n'
             '        <DataArray type="Float64" Name="c" format="ascii">%s</DataArray>\n'
             '      </CellData>\n    </Piece>\n') % asc([0.25 * i for i in range(6)])
    c.add("vti", "cell-data.vti", vti_doc(piece, extent="0 3 0 2 0 1"))
    piece = ('    <Piece Extent="5 6 -1 0 0 0">\n      <PointData>\n'
             '        <DataArray type="Int32" Name="i" NumberOfComponents="1" format="ascii" RangeMin="-3" RangeMax="3">-3 -1 1 3</DataArray>\n'
             '      </PointData>\n    </Piece>\n')
    c.add("vti", "offset-extent.vti", vti_doc(piece, extent="5 6 -1 0 0 0").replace(b'Spacing="1 1 1"', b'Spacing="-0.5 2 1"'))


# ---------------------------------------------------------------- VTK legacy

VTK_LEGACY_T = {"uint8": "unsigned_char", "int8": "char", "uint16": "unsigned_short", "int16": "short",
                "uint32": "unsigned_int", "int32": "int", "float32": "float", "float64": "double"}


def vtk_legacy(c):
    n = 12
    head = "# vtk DataFile Version 3.0\numbra fuzz seed\n%s\nDATASET STRUCTURED_POINTS\nDIMENSIONS 3 2 2\nSPACING 0.5 1 2\nORIGIN -1 0 1\n"
    for tname, vt in VTK_LEGACY_T.items():
        vals = values(n, tname)
        c.add("vtk", "ascii-%s.vtk" % tname,
              (head % "ASCII") + "POINT_DATA 12\nSCALARS v %s 1\nLOOKUP_TABLE default\n%s\n" % (vt, " ".join(str(v) for v in vals)))
        c.add("vtk", "binary-%s.vtk" % tname,
              ((head % "BINARY") + "POINT_DATA 12\nSCALARS v %s\nLOOKUP_TABLE default\n" % vt).encode() + pack(vals, tname, True) + b"\n")
    asc = " ".join(str(i) for i in range(12))
    c.add("vtk", "vectors-then-scalars.vtk", (head % "ASCII") + "POINT_DATA 12\nVECTORS vec float\n" + " ".join(["0.5"] * 36) +
          "\nNORMALS nrm float\n" + " ".join(["1"] * 36) + "\nSCALARS s int\nLOOKUP_TABLE my_table\n" + asc +
          "\nLOOKUP_TABLE my_table 2\n0 0 0 1 1 1 1 1\n")
    c.add("vtk", "field.vtk", (head % "ASCII") + "POINT_DATA 12\nFIELD FieldData 2\nvec 3 12 float\n" + " ".join(["1"] * 36) +
          "\ndensity 1 12 double\n" + asc + "\nMETADATA\nINFORMATION 0\n\n")
    c.add("vtk", "cell-data.vtk", (head % "ASCII") + "CELL_DATA 2\nSCALARS c float\nLOOKUP_TABLE default\n0.5 1.5\n"
          "POINT_DATA 12\nCOLOR_SCALARS rgb 3\n" + " ".join(["0.5"] * 36) + "\nTEXTURE_COORDINATES tc 2 float\n" +
          " ".join(["0"] * 24) + "\nTENSORS t float\n" + " ".join(["0"] * 108) + "\n")
    c.add("vtk", "aspect-ratio.vtk", "# vtk DataFile Version 2.0\nold\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 2 2 2\n"
          "ASPECT_RATIO 1 1 1\nORIGIN 0 0 0\nPOINT_DATA 8\nSCALARS scalars unsigned_char\nLOOKUP_TABLE default\n0 1 2 3 4 5 6 7\n")
    c.add("vtk", "binary-two-arrays.vtk", ((head % "BINARY") + "POINT_DATA 12\nSCALARS a short\nLOOKUP_TABLE default\n").encode() +
          pack(values(12, "int16"), "int16", True) + b"\nSCALARS b%20name double 1\nLOOKUP_TABLE default\n" +
          pack(values(12, "float64"), "float64", True) + b"\nCOLOR_SCALARS c 4\n" + bytes(48) + b"\n")
    c.add("vtk", "2d.vtk", "# vtk DataFile Version 4.2\nflat\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 4 3 1\n"
          "POINT_DATA 12\nSCALARS v float 1\nLOOKUP_TABLE default\n" + asc + "\n")


# ---------------------------------------------------------------- DICOM

def dicom_element(tag, vr, value, explicit=True, big=False):
    g, e = tag
    if isinstance(value, str):
        value = value.encode()
        if len(value) % 2:
            value += b"\0" if vr in ("UI", "OB") else b" "
    en = ">" if big else "<"
    if not explicit:
        return struct.pack(en + "HHI", g, e, len(value)) + value
    if vr in ("OB", "OW", "OF", "SQ", "UT", "UN", "OD"):
        return struct.pack(en + "HH", g, e) + vr.encode() + b"\0\0" + struct.pack(en + "I", len(value)) + value
    return struct.pack(en + "HH", g, e) + vr.encode() + struct.pack(en + "H", len(value)) + value


def us(v, big=False):
    return struct.pack(">H" if big else "<H", v)


SOP_CT = "1.2.840.10008.5.1.4.1.1.2"


def dicom_file(rows, cols, pixels, bits=16, signed=True, ts="1.2.840.10008.1.2.1", ipp=(0, 0, 0),
               iop=(1, 0, 0, 0, 1, 0), slope=None, inter=None, series="1.2.3.4.5", instance=1,
               frames=None, stored=None, encapsulated=None, spacing="0.5\\0.5", float_pixels=False,
               spp=1, photometric="MONOCHROME2"):
    explicit = ts != "1.2.840.10008.1.2"
    big = ts == "1.2.840.10008.1.2.2"
    sop = "1.2.3.4.5.%d" % instance
    meta_body = (dicom_element((2, 1), "OB", b"\0\1") + dicom_element((2, 2), "UI", SOP_CT) +
                 dicom_element((2, 3), "UI", sop) + dicom_element((2, 0x10), "UI", ts) +
                 dicom_element((2, 0x12), "UI", "1.2.3.4"))
    meta = dicom_element((2, 0), "UL", struct.pack("<I", len(meta_body))) + meta_body
    def el(tag, vr, value):
        return dicom_element(tag, vr, value, explicit, big)
    ds = b""
    ds += el((8, 0x16), "UI", SOP_CT) + el((8, 0x18), "UI", sop) + el((8, 0x60), "CS", "CT")
    ds += el((0x18, 0x50), "DS", "2")
    ds += el((0x20, 0xd), "UI", "1.2.3.4") + el((0x20, 0xe), "UI", series)
    ds += el((0x20, 0x13), "IS", str(instance))
    ds += el((0x20, 0x32), "DS", "\\".join("%g" % x for x in ipp))
    ds += el((0x20, 0x37), "DS", "\\".join("%g" % x for x in iop))
    ds += el((0x28, 2), "US", us(spp, big)) + el((0x28, 4), "CS", photometric)
    if spp > 1:
        ds += el((0x28, 6), "US", us(0, big))           # PlanarConfiguration
    if frames:
        ds += el((0x28, 8), "IS", str(frames))
    ds += el((0x28, 0x10), "US", us(rows, big)) + el((0x28, 0x11), "US", us(cols, big))
    if spacing:
        ds += el((0x28, 0x30), "DS", spacing)
    stored = stored or bits
    ds += el((0x28, 0x100), "US", us(bits, big)) + el((0x28, 0x101), "US", us(stored, big))
    ds += el((0x28, 0x102), "US", us(stored - 1, big)) + el((0x28, 0x103), "US", us(1 if signed else 0, big))
    if inter is not None:
        ds += el((0x28, 0x1052), "DS", inter)
    if slope is not None:
        ds += el((0x28, 0x1053), "DS", slope)
    if encapsulated is not None:
        # Undefined length, a basic offset table item, one fragment per frame, sequence delimiter.
        en = ">" if big else "<"
        items = struct.pack("<HHI", 0xfffe, 0xe000, 0)
        for frag in encapsulated:
            if len(frag) % 2:
                frag += b"\0"
            items += struct.pack("<HHI", 0xfffe, 0xe000, len(frag)) + frag
        items += struct.pack("<HHI", 0xfffe, 0xe0dd, 0)
        ds += struct.pack(en + "HH", 0x7fe0, 0x10) + b"OB\0\0" + struct.pack(en + "I", 0xffffffff) + items
    else:
        vr = "OF" if float_pixels else ("OW" if bits > 8 else "OB")
        if float_pixels:
            ds = ds  # float pixel data (7fe0,0008) is rare; keep OW-style pixel data
        ds += el((0x7fe0, 0x10), vr if explicit else "OW", pixels)
    if ts == "1.2.840.10008.1.2.1.99":
        co = zlib.compressobj(9, zlib.DEFLATED, -15)
        ds = co.compress(ds) + co.flush()
    return b"\0" * 128 + b"DICM" + meta + ds


def rle_frame(data, bytes_per_sample):
    """DICOM RLE: one segment per byte plane (most significant first), PackBits literal runs."""
    n = len(data) // bytes_per_sample
    segs = []
    for plane in range(bytes_per_sample):
        b = bytes(data[i * bytes_per_sample + (bytes_per_sample - 1 - plane)] for i in range(n))
        out = b""
        for i in range(0, len(b), 128):
            chunk = b[i:i + 128]
            out += bytes([len(chunk) - 1]) + chunk
        if len(out) % 2:
            out += b"\0"
        segs.append(out)
    header = struct.pack("<I", len(segs))
    off = 64
    offs = []
    for s in segs:
        offs.append(off)
        off += len(s)
    header += b"".join(struct.pack("<I", o) for o in offs) + b"\0" * 4 * (15 - len(segs))
    return header + b"".join(segs)


def dicom(c):
    rows, cols = 4, 3
    px16 = pack(values(12, "int16"), "int16")
    px16u = pack([v * 100 for v in range(12)], "uint16")
    c.add("dicom", "explicit-le.dcm", dicom_file(rows, cols, px16, slope="1", inter="-1024"))
    c.add("dicom", "implicit-le.dcm", dicom_file(rows, cols, px16, ts="1.2.840.10008.1.2"))
    c.add("dicom", "explicit-be.dcm", dicom_file(rows, cols, pack(values(12, "int16"), "int16", True), ts="1.2.840.10008.1.2.2"))
    c.add("dicom", "uint16-12bit.dcm", dicom_file(rows, cols, px16u, signed=False, stored=12, slope="0.5", inter="0.25"))
    c.add("dicom", "uint8.dcm", dicom_file(rows, cols, bytes(range(12)), bits=8, signed=False, spacing=""))
    c.add("dicom", "int32.dcm", dicom_file(rows, cols, pack(values(12, "int32"), "int32"), bits=32))
    c.add("dicom", "deflate.dcm", dicom_file(rows, cols, px16, ts="1.2.840.10008.1.2.1.99"))
    c.add("dicom", "rle.dcm", dicom_file(rows, cols, None, ts="1.2.840.10008.1.2.5", encapsulated=[rle_frame(px16, 2)]))
    c.add("dicom", "multiframe.dcm", dicom_file(rows, cols, px16 * 3, frames=3, slope="2", inter="1"))
    c.add("dicom", "multiframe-rle.dcm", dicom_file(rows, cols, None, frames=2, ts="1.2.840.10008.1.2.5",
                                                     encapsulated=[rle_frame(px16, 2), rle_frame(px16, 2)]))
    # Series: three slices along z (given out of order), one with other rescaling.
    series = []
    for k, z in enumerate((2.0, 0.0, 1.0)):
        series.append(dicom_file(rows, cols, px16, ipp=(-5, -5, z), instance=k + 1, slope="1", inter=str(-1000 - k)))
    c.add("dicom", "series-3.dcms", NEXT_FILE.join(series))
    series = [dicom_file(rows, cols, px16u, signed=False, ipp=(0, z, 0), iop=(1, 0, 0, 0, 0, -1), instance=k + 1,
                         slope="1.5", inter="0")
              for k, z in enumerate((0.0, 0.7, 1.4, 3.5))]
    c.add("dicom", "series-coronal-gap.dcms", NEXT_FILE.join(series))
    two = [dicom_file(rows, cols, px16, ipp=(0, 0, k), instance=k + 1, series="1.2.3.%d" % (k % 2)) for k in range(3)]
    c.add("dicom", "two-series.dcms", NEXT_FILE.join(two))


# ---------------------------------------------------------------- TIFF

TIFF_FMT = {"uint8": (8, 1), "int8": (8, 2), "uint16": (16, 1), "int16": (16, 2),
            "uint32": (32, 1), "int32": (32, 2), "float32": (32, 3), "float64": (64, 3)}


def packbits(data):
    out = b""
    for i in range(0, len(data), 128):
        chunk = data[i:i + 128]
        out += bytes([len(chunk) - 1]) + chunk
    return out


def lzw(data):
    """TIFF LZW (MSB-first codes, early change)."""
    out_bits = []
    bits = 9
    table = {bytes([i]): i for i in range(256)}
    nxt = 258

    def emit(code):
        out_bits.append((code, bits))
    emit(256)
    w = b""
    for ch in data:
        wc = w + bytes([ch])
        if wc in table:
            w = wc
            continue
        emit(table[w])
        table[wc] = nxt
        nxt += 1
        if nxt + 1 >= (1 << bits) and bits < 12:
            bits += 1
        if nxt >= 4093:
            emit(256)
            table = {bytes([i]): i for i in range(256)}
            nxt = 258
            bits = 9
        w = bytes([ch])
    if w:
        emit(table[w])
        nxt += 1
        if nxt + 1 >= (1 << bits) and bits < 12:
            bits += 1
    emit(257)
    acc = 0
    nacc = 0
    out = bytearray()
    for code, b in out_bits:
        acc = (acc << b) | code
        nacc += b
        while nacc >= 8:
            nacc -= 8
            out.append((acc >> nacc) & 0xff)
    if nacc:
        out.append((acc << (8 - nacc)) & 0xff)
    return bytes(out)


def tiff_file(pages, big=False, bigtiff=False):
    """pages: list of dicts with width, height, tname, data (raw bytes), and
    optional compression, rows_per_strip, tile, subfile. Strips/tiles are
    encoded here."""
    e = ">" if big else "<"
    if bigtiff:
        out = bytearray((b"MM" if big else b"II") + struct.pack(e + "HHHQ", 43, 8, 0, 0))
    else:
        out = bytearray((b"MM" if big else b"II") + struct.pack(e + "HI", 42, 0))
    first_ptr = 8 if bigtiff else 4
    prev_next = first_ptr
    for p in pages:
        w, h, tname = p["width"], p["height"], p["tname"]
        bits, fmt = TIFF_FMT[tname]
        spp = p.get("spp", 1)           # samples per pixel, chunky
        vs = bits // 8 * spp
        comp = p.get("compression", 1)
        def encode(chunk):
            if comp == 1:
                return chunk
            if comp == 32773:
                return packbits(chunk)
            if comp in (8, 32946):
                return zlib.compress(chunk)
            if comp == 5:
                return lzw(chunk)
            raise ValueError(comp)
        raw = p["data"]
        chunks = []
        if "tile" in p:
            tw, th = p["tile"]
            for ty in range(0, h, th):
                for tx in range(0, w, tw):
                    t = bytearray(tw * th * vs)
                    for r in range(th):
                        if ty + r >= h:
                            break
                        n = min(tw, w - tx)
                        src = ((ty + r) * w + tx) * vs
                        t[r * tw * vs:r * tw * vs + n * vs] = raw[src:src + n * vs]
                    chunks.append(encode(bytes(t)))
        else:
            rps = p.get("rows_per_strip", h)
            for y in range(0, h, rps):
                chunks.append(encode(raw[y * w * vs:min(h, y + rps) * w * vs]))
        offsets = []
        for ch in chunks:
            while len(out) % 2:
                out.append(0)
            offsets.append(len(out))
            out += ch
        while len(out) % 2:
            out.append(0)
        # Out-of-line arrays for offsets and byte counts.
        wsize = 8 if bigtiff else 4
        wcode = "Q" if bigtiff else "I"
        arr_off = len(out)
        for o in offsets:
            out += struct.pack(e + wcode, o)
        arr_cnt = len(out)
        for ch in chunks:
            out += struct.pack(e + wcode, len(ch))
        entries = []
        def ent(tag, typ, count, value):
            entries.append((tag, typ, count, value))
        SHORT, LONG, LONG8 = 3, 4, 16
        ent(254, LONG, 1, p.get("subfile", 0))
        ent(256, LONG, 1, w)
        ent(257, LONG, 1, h)
        ent(258, SHORT, 1, bits)
        ent(259, SHORT, 1, comp)
        ent(262, SHORT, 1, 1)
        if "tile" not in p:
            ent(273, LONG8 if bigtiff else LONG, len(chunks), ("ptr", arr_off) if len(chunks) > 1 else offsets[0])
        ent(277, SHORT, 1, spp)
        if "tile" not in p:
            ent(278, LONG, 1, p.get("rows_per_strip", h))
            ent(279, LONG8 if bigtiff else LONG, len(chunks), ("ptr", arr_cnt) if len(chunks) > 1 else len(chunks[0]))
        ent(284, SHORT, 1, 1)
        if "tile" in p:
            ent(322, SHORT, 1, p["tile"][0])
            ent(323, SHORT, 1, p["tile"][1])
            ent(324, LONG8 if bigtiff else LONG, len(chunks), ("ptr", arr_off) if len(chunks) > 1 else offsets[0])
            ent(325, LONG8 if bigtiff else LONG, len(chunks), ("ptr", arr_cnt) if len(chunks) > 1 else len(chunks[0]))
        ent(339, SHORT, 1, fmt)
        entries.sort()
        while len(out) % 2:
            out.append(0)
        ifd = len(out)
        if bigtiff:
            struct.pack_into(e + "Q", out, prev_next, ifd)
            out += struct.pack(e + "Q", len(entries))
        else:
            struct.pack_into(e + "I", out, prev_next, ifd)
            out += struct.pack(e + "H", len(entries))
        for tag, typ, count, value in entries:
            out += struct.pack(e + "HH", tag, typ)
            out += struct.pack(e + ("Q" if bigtiff else "I"), count)
            if isinstance(value, tuple):
                out += struct.pack(e + ("Q" if bigtiff else "I"), value[1])
            elif typ == SHORT:
                out += struct.pack(e + "H", value) + b"\0" * ((8 if bigtiff else 4) - 2)
            elif typ == LONG8:
                out += struct.pack(e + "Q", value)
            else:
                out += struct.pack(e + "I", value) + (b"\0" * 4 if bigtiff else b"")
        prev_next = len(out)
        out += b"\0" * (8 if bigtiff else 4)
    return bytes(out)


def tiff(c):
    w, h = 5, 4
    for tname in TIFF_FMT:
        for big in (False, True):
            if TIFF_FMT[tname][0] == 8 and big:
                continue
            data = pack(values(w * h, tname), tname, big)
            c.add("tiff", "%s-%s.tif" % (tname, "big" if big else "little"),
                  tiff_file([{"width": w, "height": h, "tname": tname, "data": data}], big=big))
    data = pack(values(w * h, "uint16"), "uint16")
    pg = {"width": w, "height": h, "tname": "uint16", "data": data}
    c.add("tiff", "pages-3.tif", tiff_file([pg, pg, pg]))
    c.add("tiff", "strips.tif", tiff_file([dict(pg, rows_per_strip=1), dict(pg, rows_per_strip=3)]))
    c.add("tiff", "tiled.tif", tiff_file([dict(pg, width=20, height=18, data=pack(values(360, "uint16"), "uint16"), tile=(16, 16))]))
    c.add("tiff", "packbits.tif", tiff_file([dict(pg, compression=32773)]))
    c.add("tiff", "deflate.tif", tiff_file([dict(pg, compression=8, rows_per_strip=2), dict(pg, compression=32946)]))
    c.add("tiff", "lzw.tif", tiff_file([dict(pg, compression=5, data=bytes(40)), dict(pg, compression=5)]))
    c.add("tiff", "reduced-page.tif", tiff_file([pg, dict(pg, width=2, height=2, data=bytes(8), subfile=1), pg]))
    c.add("tiff", "bigtiff.tif", tiff_file([pg, pg], bigtiff=True))
    c.add("tiff", "bigtiff-be-tiled.tif", tiff_file([dict(pg, width=16, height=16, data=pack(values(256, "uint16"), "uint16", True), tile=(16, 16))],
                                                 big=True, bigtiff=True))
    # Several samples per pixel (components: fuzz_load reads them with --component).
    c.add("tiff", "rgb.tif", tiff_file([dict(pg, spp=3, data=pack(values(3 * w * h, "uint16"), "uint16"), rows_per_strip=2)] * 2))
    c.add("tiff", "rgb-tiled.tif", tiff_file([dict(pg, spp=2, width=16, height=16, data=pack(values(512, "uint16"), "uint16"),
                                                  tile=(16, 16))]))
    # A stack of files (the target writes them into a folder).
    one = tiff_file([pg])
    c.add("tiff", "stack-3.tifs", NEXT_FILE.join([one, tiff_file([pg, pg]), one]))


# ---------------------------------------------------------------- Voreen .vvd and .dat

def vvd(c):
    for fmt, dims in (("uint8", (16, 16, 16)), ("uint16", (16, 16, 8)), ("int16", (8, 8, 8)), ("float", (8, 8, 8)),
                      ("double", (8, 8, 4)), ("int8", (4, 4, 4)), ("uint32", (8, 8, 4)), ("int32", (8, 4, 4))):
        c.add("vvd", "%s.vvd" % fmt,
              '<?xml version="1.0" ?>\n<VoreenData version="1">\n  <Volumes>\n    <Volume>\n'
              '      <RawData filename="d.raw" format="%s" x="%d" y="%d" z="%d" />\n'
              '      <MetaData>\n'
              '        <MetaItem name="Offset" type="Vec3MetaData"><value x="-1" y="0.5" z="2" /></MetaItem>\n'
              '        <MetaItem name="Spacing" type="Vec3MetaData"><value x="0.5" y="0.5" z="1.25" /></MetaItem>\n'
              '        <MetaItem name="Transformation" type="Mat4MetaData"><value.row0 x="1" y="0" z="0" w="0" /></MetaItem>\n'
              '        <MetaItem name="RealWorldMapping" type="RealWorldMappingMetaData"><value scale="1" offset="0" unit="" /></MetaItem>\n'
              '      </MetaData>\n    </Volume>\n  </Volumes>\n</VoreenData>\n' % ((fmt,) + dims))
    c.add("vvd", "minimal.vvd", '<VoreenData><Volumes><Volume><RawData filename="s0.raw" format="uint8" x="8" y="8" z="8"/></Volume></Volumes></VoreenData>')
    c.add("vvd", "two-volumes.vvd", '<VoreenData version="1"><Volumes>'
          '<Volume><RawData filename="./s1.raw" format="uint16" x="16" y="8" z="2"/><MetaData/></Volume>'
          '<Volume><RawData filename="d.raw" format="uint8" x="1" y="1" z="1"/></Volume></Volumes></VoreenData>')


def dat(c):
    for fmt, dims in (("UCHAR", "16 16 16"), ("USHORT", "16 16 8"), ("SHORT", "8 8 8"), ("FLOAT", "8 8 8"),
                      ("DOUBLE", "8 8 4"), ("CHAR", "4 4 4"), ("UINT", "8 8 4"), ("INT", "8 4 4"),
                      ("UINT8", "8 8 8"), ("INT16", "8 8 8"), ("FLOAT32", "8 8 4"), ("UNSIGNED_SHORT", "8 8 8")):
        c.add("dat", "voreen-%s.dat" % fmt.lower(),
              "ObjectFileName: d.raw\nTaggedFileName: ---\nResolution: %s\nSliceThickness: 0.5 0.5 1\n"
              "Format: %s\nObjectType: TORUS\nObjectModel: I\nGridType: EQUIDISTANT\n" % (dims, fmt))
    c.add("dat", "inviwo.dat", "RawFile: d.raw\nResolution: 8 8 8\nFormat: UINT16\nByteOrder: BigEndian\n"
          "DataRange: 0 65535\nValueRange: 0 1\nBasisVector1: 4 0 0\nBasisVector2: 0 0 8\nBasisVector3: 0 -2 0\nOffset: -2 0 1\n")
    c.add("dat", "inviwo-spacing.dat", "rawfile: s2.raw\ndimensions: 8, 8, 8\nformat: uint8\nspacing: 1 2 3\nbyteorder: littleendian\n")
    c.add("dat", "byte-offset.dat", "# a comment\n\nObjectFileName: d.raw\r\nResolution: 8 8 8\r\nFormat: UCHAR\r\nByteOffset: 1024\r\n")


# ---------------------------------------------------------------- transfer functions

def tf(c):
    c.add("tf", "paraview-list.json",
          '[{"ColorSpace": "RGB", "Name": "Bone", "NanColor": [1, 0, 0],\n'
          '  "Points": [-1000, 0, 0.5, 0, 200, 0.2, 0.5, 0, 1500, 0.9, 0.3, 0.8],\n'
          '  "RGBPoints": [-1000, 0, 0, 0, 200, 0.9, 0.8, 0.6, 1500, 1, 1, 1]}]\n')
    c.add("tf", "paraview-object.json", '{"Name": "ramp", "RGBPoints": [0, 0, 0, 1, 1, 1, 0, 0]}')
    c.add("tf", "paraview-unsorted.json", '{"RGBPoints": [1, 1, 1, 1, 0, 0, 0, 0, 0.5, 0.5, 0.2, 0.1], '
          '"Points": [1, 1, 0.5, 0, 0, 0, 0.5, 0, 0.5, 0.5, 0.1, 1]}')
    c.add("tf", "paraview-step.json", '[{"RGBPoints": [0, 0, 0, 0, 0, 1, 1, 1], "Points": [0, 0, 0.5, 0, 0, 1, 0.5, 0, 10, 1, 0.9, 0.99]}]')
    c.add("tf", "paraview-sharp.json", '[{"RGBPoints": [-1e3, 0, 0, 0, 1e3, 1, 1, 1], "Points": [-1e3, 0, 0.2, 0.6, 1e3, 1, 0.5, 0.3]}]')
    c.add("tf", "slicer.vp", "1\n1\n0.9\n0.1\n0.2\n10\n"
          "8 -1000 0 100 0.05 300 0.4 3000 0.8\n4 0 1 255 1\n16 -1000 0 0 0 100 0.8 0.4 0.3 300 1 1 0.9 3000 1 1 1\n")
    c.add("tf", "slicer-gradient.vp", "0\n0\n0.7\n0.2\n0.1\n20\n4 0 0 1 1\n6 0 0 50 0.5 100 1\n8 0 0 0 0 1 1 1 1\n")
    c.add("tf", "slicer-steps.vp", "1\n1\n1\n1\n1\n1\n8 0 0 0 1 0 0.5 1 1\n2 0 1\n12 0 1 0 0 0 0 1 0 0 0 0 1\n")
    c.add("tf", "presets.xml",
          '<?xml version="1.0" encoding="UTF-8"?>\n<MRML version="Slicer4.4.0" userTags="">\n'
          ' <VolumeProperty selected="false" hideFromEditors="false" name="CT-AAA" gradientOpacity="4 0 1 255 1" '
          'specular="0.2" shade="1" ambient="0.1" colorTransfer="16 -3024 0 0 0 143.556 0.6 0.2 0.1 166.222 0.9 0.6 0.4 3071 1 1 1" '
          'specularPower="10" diffuse="0.9" interpolation="1" scalarOpacity="12 -3024 0 143.556 0 166.222 0.68 214.389 0.83 419.736 0.84 3071 0.86"></VolumeProperty>\n'
          ' <VolumeProperty name="CT-Bone" scalarOpacity="8 -3024 0 -16 0 641 0.72 3071 0.71" '
          'colorTransfer="16 -3024 0 0 0 -16 0.73 0.25 0.3 641 0.9 0.82 0.56 3071 1 1 1" gradientOpacity="4 0 1 255 1"/>\n'
          '</MRML>\n')
    c.add("tf", "one-property.xml", '<VolumeProperty name="x" scalarOpacity="4 0 0 1 1" colorTransfer="8 0 0 0 0 1 1 1 1"/>')


# ---------------------------------------------------------------- scenes and the command line

def scene(c):
    c.add("scene", "full.json",
          '{\n  "input": "head.nhdr",\n  "output": "out/head.png",\n  "tf": "ct-bone",\n  "shadows": "lightvolume",\n'
          '  "shading": "phong",\n  "size": [640, 480],\n  "view": [30, 10],\n  "step": 0.25,\n  "ambient": 0.2,\n'
          '  "diffuse": 0.8,\n  "specular": 0.3,\n  "shininess": 32,\n  "light-dir": [1, -1, 2],\n  "light-color": [1, 0.9, 0.8],\n'
          '  "background": [0, 0, 0.1],\n  "threads": 2,\n  "two-sided": true,\n  "alpha": false,\n  "quiet": true\n}\n')
    c.add("scene", "raw.json", '{"input": "/data/v.raw", "raw": "3,2,2,uint16,big", "spacing": [0.5, 0.5, 1], '
          '"origin": [0, 0, -5], "output": "v.pfm", "tf": "tf/bone.json", "perspective": 40, "zoom": 1.5, '
          '"up": [0, 1, 0], "chromatic": true, "light-grid-scale": 0.5, "no-empty-skip": true, "stats": true}')
    c.add("scene", "phase.json", '{"input": "cloud.nrrd", "shading": "phase", "density-scale": 40, "phase-g": 0.6, '
          '"light-blur": 2, "light-buffer": 256, "ert": 0.95, "opacity-unit": 0.01, "light-elevation": 30, '
          '"light-azimuth": -20, "light-intensity": 1.2, "view-dir": [0, 1, 0], "parallel-scale": 50, "gradient-scale": 0.1}')
    c.add("scene", "minimal.json", '{"input": "a.nrrd"}')
    c.add("scene", "array.json", '{"input": "v.vti", "array": "density", "json": true, "tf": "presets.xml#CT-AAA"}')


def cli(c):
    c.add("cli", "render-basic", "head.nhdr\n-o\nhead.png")
    c.add("cli", "render-all", "\n".join([
        "ct.nrrd", "--output", "bone.png", "--tf", "ct-bone", "--view", "30,10", "--size", "1024x768",
        "--shadows", "raymarch", "--shading", "hybrid", "--ambient", "0.1", "--diffuse", "0.9", "--specular", "0.5",
        "--shininess", "40", "--two-sided", "--gradient-scale", "2", "--step", "0.25", "--opacity-unit", "0.5",
        "--ert", "0.95", "--no-empty-skip", "--up", "0,0,1", "--parallel-scale", "100", "--zoom", "2",
        "--light-elevation", "30", "--light-azimuth", "-15", "--light-intensity", "1.5", "--light-color", "1,0.9,0.8",
        "--background", "0.1,0.2,0.3", "--alpha", "--threads", "3", "--stats", "--quiet", "--chromatic"]))
    c.add("cli", "render-raw", "\0".join(["vol.raw", "--raw", "256,256,128,uint16,little", "--spacing", "0.5,0.5,1",
                                           "--origin", "-1,-2,-3", "-o", "v.pfm"]))
    c.add("cli", "render-phase", "\n".join(["cloud.nrrd", "-o", "c.png", "--shading", "phase", "--density-scale", "40",
                                            "--phase-g", "0.6", "--light-blur", "1.5", "--light-buffer", "512",
                                            "--perspective", "45", "--view-dir", "0,1,-0.5", "--light-dir", "1,1,1",
                                            "--light-grid-scale", "0.5", "--shadows", "lightvolume"]))
    c.add("cli", "info-json", "head.nhdr\n--json\n--array\nscalars")
    c.add("cli", "probe", "head.nhdr\n10.5\n20\n-30\n.5")


# ---------------------------------------------------------------- long values

def long_values(c):
    """Headers with long values (kilobytes), which libFuzzer's default
    4096-byte inputs and slow length growth never reach: a 5,000-character
    data file name, a 2,000-character junk line, long keys and values, and a
    header whose binary payload runs into it (no blank line, no newline).
    run.sh gives the text targets -max_len=65536 so these stay whole."""
    name = "d" * 4995 + ".raw"
    junk = "x" * 2000
    num = "1" * 3000
    nrrd_base = "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 16 16 16\nencoding: raw\n"
    c.add("nrrd", "long-datafile.nhdr", nrrd_base + "data file: %s\n" % name)
    c.add("nrrd", "long-junk.nhdr", nrrd_base + junk + "\ndata file: d.raw\n")
    c.add("nrrd", "long-key.nhdr", nrrd_base + "k" * 4000 + ":=" + "v" * 8000 + "\ndata file: d.raw\n")
    c.add("nrrd", "long-sizes.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 %s\nencoding: raw\n\n" % num)
    c.add("nrrd", "long-content.nhdr", nrrd_base + "content: " + "c" * 20000 + "\nspacings: " + "0." + "0" * 1000 + "1 1 1\ndata file: d.raw\n")
    c.add("nrrd", "long-list.nhdr", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 16 32 3\nencoding: raw\ndata file: LIST\n"
          + "s0.raw\n" + "./" * 3000 + "s1.raw\ns2.raw\n")
    c.add("nrrd", "merged-payload.nrrd", b"NRRD0004\ntype: uint8\ndimension: 3\nsizes: 16 16 16\nencoding: raw" + bytes(range(256)) * 16)
    c.add("nrrd", "merged-gzip.nrrd", b"NRRD0004\ntype: uint8\ndimension: 3\nsizes: 16 16 16\nencoding: gzip\n" + gz(bytes(range(256)) * 16))
    mhd_base = "ObjectType = Image\nNDims = 3\nDimSize = 16 16 16\nElementType = MET_UCHAR\n"
    c.add("mhd", "long-datafile.mhd", mhd_base + "ElementDataFile = %s\n" % name)
    c.add("mhd", "long-junk.mhd", mhd_base + junk + "\nElementDataFile = d.raw\n")
    c.add("mhd", "long-key.mhd", mhd_base + "K" * 4000 + " = " + "v" * 8000 + "\nElementDataFile = d.raw\n")
    c.add("mhd", "long-spacing.mhd", mhd_base + "ElementSpacing = %s 1 1\nElementDataFile = d.raw\n" % num)
    c.add("mhd", "long-list.mhd", "NDims = 3\nDimSize = 16 32 3\nElementType = MET_UCHAR\nElementDataFile = LIST\ns0.raw\n"
          + " " * 3000 + "s1.raw\ns2.raw\n")
    c.add("mhd", "merged-payload.mha", b"NDims = 3\nDimSize = 16 16 16\nElementType = MET_UCHAR\nElementDataFile = LOCAL" + bytes(range(256)) * 16)
    c.add("mhd", "merged-zlib.mha", b"NDims = 3\nDimSize = 16 16 16\nElementType = MET_UCHAR\nCompressedData = True\nElementDataFile = LOCAL\n"
          + zlib.compress(bytes(range(256)) * 16))
    vtk_head = "# vtk DataFile Version 3.0\n%s\nBINARY\nDATASET STRUCTURED_POINTS\nDIMENSIONS 16 16 16\n"
    c.add("vtk", "long-title.vtk", (vtk_head % ("t" * 5000)) + "POINT_DATA 4096\nSCALARS v unsigned_char\nLOOKUP_TABLE default\n"
          + "\0" * 4096)
    c.add("vtk", "long-junk.vtk", (vtk_head % "t") + junk + "\nPOINT_DATA 4096\nSCALARS v unsigned_char\nLOOKUP_TABLE default\n" + "\0" * 4096)
    c.add("vtk", "long-name.vtk", (vtk_head % "t") + "SPACING %s 1 1\nPOINT_DATA 4096\nSCALARS %s unsigned_char 1\nLOOKUP_TABLE %s\n"
          % (num, "n" * 6000, "l" * 6000) + "\0" * 4096)
    c.add("vtk", "merged-payload.vtk", ((vtk_head % "t") + "POINT_DATA 4096\nSCALARS v unsigned_char\nLOOKUP_TABLE default").encode()
          + bytes(range(256)) * 16)
    c.add("vvd", "long-filename.vvd", '<VoreenData><Volumes><Volume><RawData filename="%s" format="uint8" x="16" y="16" z="16"/>'
          '</Volume></Volumes></VoreenData>' % name)
    c.add("vvd", "long-attrs.vvd", '<VoreenData><Volumes><Volume><RawData filename="d.raw" format="%s" x="%s" y="16" z="16" %s="1"/>'
          '<MetaData><MetaItem name="Spacing" type="Vec3MetaData"><value x="%s" y="1" z="1"/></MetaItem></MetaData>'
          '</Volume></Volumes></VoreenData>' % ("u" * 3000, num, "a" * 3000, num))
    c.add("dat", "long-objectfile.dat", "ObjectFileName: %s\nResolution: 16 16 16\nFormat: UCHAR\n" % name)
    c.add("dat", "long-junk.dat", junk + "\nObjectFileName: d.raw\nResolution: 16 16 16\nFormat: UCHAR\n")
    c.add("dat", "long-key.dat", "K" * 4000 + ": " + "v" * 8000 + "\nObjectFileName: d.raw\nResolution: 16 16 %s\nSliceThickness: %s 1 1\nFormat: UCHAR\n"
          % (num, num))
    c.add("dat", "merged-payload.dat", b"ObjectFileName: d.raw\nResolution: 16 16 16\nFormat: UCHAR" + bytes(range(256)) * 16)
    c.add("vti", "long-attrs.vti", vti_doc('    <Piece Extent="0 2 0 1 0 1">\n      <PointData Scalars="%s">\n'
          '        <DataArray type="UInt8" Name="%s" format="ascii">%s</DataArray>\n      </PointData>\n    </Piece>\n'
          % ("s" * 5000, "s" * 5000, " ".join(["1"] * 12) + " " * 20000), extra=' Junk="%s"' % junk))
    c.add("tf", "long-paraview.json", '{"Name": "%s", "RGBPoints": [0, 0, 0, 1, %s, 1, 0, 0]}' % ("n" * 5000, num))
    c.add("tf", "long-slicer.vp", "1\n1\n0.9\n0.1\n0.2\n10\n4 0 0 %s 1\n4 0 1 255 1\n8 0 0 0 0 1 1 1 1\n" % num)
    c.add("scene", "long-input.json", '{"input": "%s", "output": "%s.png", "tf": "%s"}' % (name, "o" * 5000, junk))
    c.add("cli", "long-args", "\n".join([name, "-o", "o" * 5000 + ".png", "--size", num + "x" + num, "--view", num + "," + num]))


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: make_corpus.py OUTDIR")
    root = sys.argv[1]
    if os.path.isdir(root):
        shutil.rmtree(root)
    os.makedirs(root)
    c = Corpus(root)
    for gen in (raw, nrrd, mhd, nifti, vti, vtk_legacy, dicom, tiff, vvd, dat, tf, scene, cli, long_values):
        gen(c)
    total = sum(os.path.getsize(os.path.join(d, f)) for d, _, fs in os.walk(root) for f in fs)
    print("make_corpus: %d files, %d bytes in %s" % (c.count, total, root))


if __name__ == "__main__":
    main()
