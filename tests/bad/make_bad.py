#!/usr/bin/env python3
"""make_bad.py -- a corpus of malformed volume, transfer-function and
scene files, each with the error umbra must give for it.

    make_bad.py OUTDIR                 write the files (and OUTDIR/cases.tsv)
    make_bad.py --check UMBRA OUTDIR   write them, run the tool on each, check

For every case the tool (`umbra info FILE`, or `umbra render` for transfer
functions and scenes) must exit with status 1 (not a signal), print
nothing on stdout, and exactly one line on stderr that names the file and
contains the expected text from the table below; no output image may be
left. Valid files are made with fuzz/make_corpus.py's generators and then
broken: truncated data, lying headers, absurd, overflowing, zero and
negative dimensions, unknown types, corrupt gzip/zlib/base64, broken XML,
missing detached files, one format under another's name. NRRD and
MetaImage cases that tests/test_readers.c already runs are not repeated."""
import base64
import concurrent.futures
import glob
import gzip
import io
import os
import shutil
import struct
import subprocess
import sys
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "fuzz"))
import make_corpus as mc  # noqa: E402

CASES = []       # (name, files {relpath: bytes}, target relpath, command, extra args, expected text)


def case(name, files, expect, target=None, cmd="info", args=()):
    if isinstance(files, (bytes, str)):
        files = {name: files}
    files = {k: (v.encode() if isinstance(v, str) else v) for k, v in files.items()}
    CASES.append((name, files, target or name, cmd, list(args), expect))


def gz(data):
    return mc.gz(data)


def set16(b, off, v, e="<"):
    b = bytearray(b)
    struct.pack_into(e + "h", b, off, v)
    return bytes(b)


def set32f(b, off, v, e="<"):
    b = bytearray(b)
    struct.pack_into(e + "f", b, off, v)
    return bytes(b)


# ------------------------------------------------------------------ raw

def raw_cases():
    case("raw/short.raw", bytes(10), "truncated", args=["--raw", "4,4,4,uint8"])
    case("raw/overflow.raw", bytes(10), "absurdly large", args=["--raw", "2147483647,2147483647,2147483647,float64"])
    case("raw/huge.raw", bytes(10), "truncated", args=["--raw", "100000,100000,100000,float64,big"])
    case("raw/folder.raw", {"raw/folder.raw/x": b""}, "is a folder", target="raw/folder.raw", args=["--raw", "1,1,1,uint8"])
    case("raw/no-layout.raw", bytes(64), "--raw NX,NY,NZ,TYPE")


# ------------------------------------------------------------------ NIfTI

def nifti_cases():
    body = mc.pack(mc.values(12, "int16"), "int16")
    good = mc.nifti1_header((3, 2, 2), "int16") + bytes(4) + body
    case("nifti/header-cut.nii", good[:200], "truncated")
    case("nifti/zero-dim.nii", set16(good, 42, 0), "dim[1] is 0")
    case("nifti/negative-dim.nii", set16(good, 44, -5), "dim[2] is -5")
    case("nifti/dim0-zero.nii", set16(good, 40, 0), "dim[0] is 0")
    case("nifti/dim0-nine.nii", set16(good, 40, 9), "dim[0] is 9")
    case("nifti/complex.nii", set16(good, 70, 32), "datatype 32")
    case("nifti/float128.nii", set16(good, 70, 1536), "datatype 1536")
    case("nifti/rgb-cut.nii", set16(good, 70, 128), "truncated")
    case("nifti/unknown-type.nii", set16(good, 70, 12345), "datatype 12345")
    case("nifti/bad-sizeof.nii", b"\x7b\0\0\0" + good[4:], "not a NIfTI or ANALYZE file")
    case("nifti/data-cut.nii", good[:-7], "truncated")
    case("nifti/offset-past-end.nii", set32f(good, 108, 1e9), "truncated")
    case("nifti/offset-fraction.nii", set32f(good, 108, 352.5), "vox_offset")
    case("nifti/offset-nan.nii", set32f(good, 108, float("nan")), "vox_offset")
    case("nifti/big-endian-cut.nii", (mc.nifti1_header((3, 2, 2), "int16", big=True) + bytes(4) + body)[:-1], "truncated")
    case("nifti/dims-lie.nii", set16(set16(good, 42, 1000), 44, 1000), "truncated")
    h2 = mc.nifti2_header((3, 2, 2), "float64") + bytes(4) + mc.pack(mc.values(12, "float64"), "float64")
    b = bytearray(h2)
    struct.pack_into("<q", b, 24, 1 << 50)
    case("nifti/n2-absurd-dim.nii", bytes(b), "dim[1] is")
    b = bytearray(h2)
    struct.pack_into("<3q", b, 24, 1 << 39, 1 << 39, 1 << 39)
    case("nifti/n2-overflow.nii", bytes(b), "absurdly large")
    b = bytearray(h2)
    struct.pack_into("<q", b, 24, -3)
    case("nifti/n2-negative-dim.nii", bytes(b), "dim[1] is -3")
    case("nifti/n2-no-magic.nii", h2[:4] + b"xyz\0" + h2[8:], "NIfTI-2 magic")
    b = bytearray(h2)
    struct.pack_into("<q", b, 168, -1)
    case("nifti/n2-negative-offset.nii", bytes(b[:-8]), "truncated")
    case("nifti/gzip-corrupt.nii.gz", b"\x1f\x8b\x08\x00\0\0\0\0\0\x03" + bytes(range(200)), "cannot read its header")
    case("nifti/gzip-cut.nii.gz", gz(good)[:40], "truncated")
    big = mc.nifti1_header((200, 200, 200), "float64") + bytes(4)
    case("nifti/gzip-claims-more.nii.gz", gz(big + bytes(1000)), "more than the compressed")
    case("nifti/pair-no-img.hdr", mc.nifti1_header((4, 4, 4), "uint8", magic=b"ni1\0", vox_offset=0.0), "is missing")
    case("nifti/pair-short-img.hdr", {"nifti/pair-short-img.hdr": mc.nifti1_header((8, 8, 8), "uint8", magic=b"ni1\0", vox_offset=0.0),
                                      "nifti/pair-short-img.img": bytes(100)}, "truncated", target="nifti/pair-short-img.hdr")
    case("nifti/img-no-hdr.img", bytes(64), "cannot read its header")
    case("nifti/empty.nii", b"", "not a NIfTI or ANALYZE file")


# ------------------------------------------------------------------ VTK XML

def vti_piece(arrays, extent="0 2 0 1 0 1", data="PointData"):
    return '    <Piece Extent="%s">\n      <%s>\n%s      </%s>\n    </Piece>\n' % (extent, data, arrays, data)


def ascii_array(vals, t="UInt8", name="v", extra=""):
    return '        <DataArray type="%s" Name="%s" format="ascii"%s>%s</DataArray>\n' % (t, name, extra, " ".join(str(v) for v in vals))


def binary_array(payload, t="UInt8", name="v"):
    return '        <DataArray type="%s" Name="%s" format="binary">%s</DataArray>\n' % (t, name, payload)


def good64_12():
    return base64.b64encode(struct.pack("<I", 12) + bytes(range(12))).decode()


def vti_cases():
    doc = mc.vti_doc
    twelve = list(range(12))
    ok = vti_piece(ascii_array(twelve))
    case("vti/unclosed.vti", doc(ok)[:-20], "not well-formed XML")
    case("vti/garbage-after.vti", doc(ok) + b"<extra>", "not well-formed XML")
    case("vti/not-vtk.vti", '<?xml version="1.0"?><Foo><Bar/></Foo>', "not a VTK XML file")
    case("vti/polydata.vti", '<VTKFile type="PolyData"><PolyData/></VTKFile>', "PolyData")
    case("vti/no-whole-extent.vti", doc(ok).replace(b'WholeExtent="0 2 0 1 0 1"', b""), "no WholeExtent")
    case("vti/reversed-extent.vti", doc(ok, extent="2 0 0 1 0 1"), "WholeExtent")
    case("vti/five-extent.vti", doc(ok, extent="0 2 0 1 0"), "WholeExtent")
    case("vti/absurd-extent.vti", doc(ok, extent="0 2000000000000 0 2000000000000 0 2000000000000"), "WholeExtent")
    case("vti/overflow-extent.vti", doc(ok, extent="0 1099511627776 0 1099511627776 0 1099511627776"), "absurdly large")
    case("vti/huge-extent.vti", doc(vti_piece(ascii_array(twelve), extent="0 99999 0 99999 0 99999"), extent="0 99999 0 99999 0 99999"), "has at most 13 values")
    case("vti/lying-extent.vti", doc(vti_piece(ascii_array(twelve), extent="0 999 0 999 0 999"), extent="0 999 0 999 0 999"), "has at most 13 values")
    case("vti/pieces-cover-little.vti", doc(ok, extent="0 4294967295 0 1 0 1"), "cover 12 of the WholeExtent's")
    case("vti/pieces-cover-little-rows.vti", doc(ok, extent="0 2 0 2147483649 0 1"), "cover 12 of the WholeExtent's")
    case("vti/lying-extent-binary.vti", doc(vti_piece(binary_array(good64_12()), extent="0 999 0 999 0 999"), extent="0 999 0 999 0 999"), "truncated")
    case("vti/lying-extent-zlib.vti", doc(vti_piece(binary_array(good64_12()), extent="0 999 0 999 0 999"), extent="0 999 0 999 0 999",
                                          compressor="vtkZLibDataCompressor"), "truncated")
    case("vti/int64.vti", doc(vti_piece(ascii_array(twelve, t="Int64"))), "Int64")
    case("vti/no-type.vti", doc(vti_piece('        <DataArray Name="v" format="ascii">1 2</DataArray>\n')), "(none)")
    case("vti/three-components.vti", doc(vti_piece(ascii_array(list(range(36)), extra=' NumberOfComponents="3"'))), "3 components")
    case("vti/zero-components.vti", doc(vti_piece(ascii_array(twelve, extra=' NumberOfComponents="0"'))), "NumberOfComponents")
    case("vti/ascii-300.vti", doc(vti_piece(ascii_array([300] + twelve[1:]))), "not a valid UInt8")
    case("vti/ascii-fraction.vti", doc(vti_piece(ascii_array([0.5] + twelve[1:], t="Int16"))), "not a valid Int16")
    case("vti/ascii-word.vti", doc(vti_piece(ascii_array(["x"] + twelve[1:]))), "not a number")
    case("vti/ascii-too-many.vti", doc(vti_piece(ascii_array(twelve + [1]))), "more values")
    case("vti/ascii-too-few.vti", doc(vti_piece(ascii_array(twelve[:5]))), "has at most 5 values")
    raw = bytes(range(12))
    good64 = base64.b64encode(struct.pack("<I", 12) + raw).decode()
    case("vti/base64-bad-char.vti", doc(vti_piece(binary_array(good64[:5] + "*" + good64[6:]))), "not base64")
    case("vti/base64-cut.vti", doc(vti_piece(binary_array(good64[:10]))), "truncated")
    case("vti/base64-cut-quad.vti", doc(vti_piece(binary_array(good64[:-1]))), "base64 text ends")
    case("vti/base64-misplaced-pad.vti", doc(vti_piece(binary_array("A=AA" + good64[4:]))), "padding")
    case("vti/base64-pad-bits.vti", doc(vti_piece(binary_array(base64.b64encode(struct.pack("<I", 12) + raw).decode()[:-4] + "AAB="))), "non-zero padding bits")
    case("vti/binary-size-lies.vti", doc(vti_piece(binary_array(base64.b64encode(struct.pack("<I", 13) + raw + b"x").decode()))), "holds 13 bytes")
    case("vti/binary-extra.vti", doc(vti_piece(binary_array(good64 + "AAAA"))), "more data")
    data = bytes(range(64))
    hdr, blocks = mc.vti_blocks(data, 40)
    zpiece = lambda payload: vti_piece(binary_array(payload), extent="0 3 0 3 0 3")
    case("vti/zlib-corrupt.vti", doc(zpiece(base64.b64encode(hdr).decode() + base64.b64encode(blocks[:5] + b"\xff\xff\xff" + blocks[8:]).decode()),
                                     extent="0 3 0 3 0 3", compressor="vtkZLibDataCompressor"), "block 1 of 2")
    bad_hdr = struct.pack("<III", 7, 40, 24) + hdr[12:]
    case("vti/zlib-header-lies.vti", doc(zpiece(base64.b64encode(bad_hdr).decode() + base64.b64encode(blocks).decode()),
                                         extent="0 3 0 3 0 3", compressor="vtkZLibDataCompressor"), "compression header")
    big_csize = hdr[:12] + struct.pack("<II", 0xffffff00, 0xffffff00)
    case("vti/zlib-sizes-past-end.vti", doc(zpiece(base64.b64encode(big_csize).decode() + base64.b64encode(blocks).decode()),
                                            extent="0 3 0 3 0 3", compressor="vtkZLibDataCompressor"), "run past the end")
    case("vti/zlib-short.vti", doc(zpiece(base64.b64encode(hdr).decode() + base64.b64encode(blocks[:-6]).decode()),
                                   extent="0 3 0 3 0 3", compressor="vtkZLibDataCompressor"), "run past the end")
    case("vti/lz4.vti", doc(ok, compressor="vtkLZ4DataCompressor"), "vtkLZ4DataCompressor")
    case("vti/byte-order.vti", doc(ok).replace(b"LittleEndian", b"MiddleEndian"), "byte_order")
    case("vti/header-type.vti", doc(ok, header64=True).replace(b"UInt64", b"UInt16"), "header_type")
    app = ('        <DataArray type="UInt8" Name="v" format="appended" offset="%s"/>\n')
    appended = b'  <AppendedData encoding="raw">_' + struct.pack("<I", 12) + raw + b"\n  </AppendedData>\n"
    case("vti/appended-offset-past.vti", doc(vti_piece(app % "100000"), appended=appended), "past the end")
    case("vti/appended-offset-negative.vti", doc(vti_piece(app % "-4"), appended=appended), "offset")
    case("vti/appended-missing.vti", doc(vti_piece(app % "0")), "no AppendedData")
    case("vti/appended-no-underscore.vti", doc(vti_piece(app % "0"), appended=appended.replace(b"_", b"", 1)), "'_'")
    case("vti/appended-cut.vti", doc(vti_piece(app % "0"), appended=appended)[:-45], "truncated")
    case("vti/appended-encoding.vti", doc(vti_piece(app % "0"), appended=appended.replace(b'"raw"', b'"rot13"')), "rot13")
    case("vti/no-piece.vti", doc(""), "no Piece")
    case("vti/piece-outside.vti", doc(vti_piece(ascii_array(twelve), extent="0 2 0 1 0 5")), "outside the WholeExtent")
    case("vti/two-imagedata.vti", doc(ok).replace(b"</ImageData>", b"</ImageData><ImageData WholeExtent=\"0 0 0 0 0 0\"/>"), "two ImageData")
    case("vti/no-arrays.vti", doc(vti_piece("")), "no data arrays")
    case("vti/missing-array.vti", doc(ok), "no array named", args=["--array", "density"])
    case("vti/piece-missing-array.vti", doc(vti_piece(ascii_array(list(range(6))), extent="0 2 0 1 0 0") +
                                            vti_piece(ascii_array(list(range(6)), name="w"), extent="0 2 0 1 1 1")), "piece 1 has no array")
    case("vti/spacing-zero.vti", doc(ok).replace(b'Spacing="1 1 1"', b'Spacing="1 0 1"'), "spacing 0 along y")
    case("vti/direction-zero.vti", doc(ok).replace(b'Spacing="1 1 1"', b'Spacing="1 1 1" Direction="0 0 0 0 1 0 0 0 1"'), "zero column")
    case("vti/empty.vti", b"", "is empty")


# ------------------------------------------------------------------ VTK legacy

def vtk_cases():
    head = "# vtk DataFile Version 3.0\nbad\n%s\nDATASET STRUCTURED_POINTS\nDIMENSIONS %s\nSPACING 1 1 1\nORIGIN 0 0 0\n"
    asc = lambda n: " ".join(str(i % 200) for i in range(n))
    case("vtk/not-vtk.vtk", "# vtk Datafile\nnothing\n", "not a VTK legacy file")
    case("vtk/third-line.vtk", head.replace("%s\nDATASET", "UTF8\nDATASET") % "2 2 2", "ASCII or BINARY")
    case("vtk/unstructured.vtk", "# vtk DataFile Version 3.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 0 float\n", "UNSTRUCTURED_GRID")
    case("vtk/zero-dim.vtk", head % ("ASCII", "0 2 2"), "DIMENSIONS value")
    case("vtk/negative-dim.vtk", head % ("ASCII", "-3 2 2"), "DIMENSIONS value")
    case("vtk/huge-dim.vtk", head % ("ASCII", "2147483649 2 2"), "DIMENSIONS value")
    case("vtk/no-dims-data.vtk", "# vtk DataFile Version 3.0\nx\nASCII\nDATASET STRUCTURED_POINTS\nPOINT_DATA 8\n", "before DIMENSIONS")
    case("vtk/no-dimensions.vtk", "# vtk DataFile Version 3.0\nx\nASCII\nDATASET STRUCTURED_POINTS\nSPACING 1 1 1\n", "no DIMENSIONS")
    case("vtk/lying-dims-binary.vtk", (head % ("BINARY", "100000 100000 100000") + "POINT_DATA 1000000000000000\nSCALARS v float\nLOOKUP_TABLE default\n").encode() + bytes(64), "truncated")
    case("vtk/lying-dims-ascii.vtk", head % ("ASCII", "1000 1000 1000") + "POINT_DATA 1000000000\nSCALARS v float\nLOOKUP_TABLE default\n" + asc(100), "truncated")
    case("vtk/count-mismatch.vtk", head % ("ASCII", "2 2 2") + "CELL_DATA 5\n", "does not match")
    case("vtk/complex-type.vtk", head % ("ASCII", "2 2 2") + "POINT_DATA 8\nSCALARS v complex\nLOOKUP_TABLE default\n" + asc(8), "cannot read or skip")
    case("vtk/long-type.vtk", head % ("ASCII", "2 2 2") + "POINT_DATA 8\nSCALARS v vtktypeint64\nLOOKUP_TABLE default\n" + asc(8), "does not hold")
    case("vtk/bit-type.vtk", head % ("BINARY", "2 2 2") + "POINT_DATA 8\nSCALARS v bit\nLOOKUP_TABLE default\n\x55\n", "does not hold")
    case("vtk/five-components.vtk", head % ("ASCII", "2 2 2") + "POINT_DATA 8\nSCALARS v float 5\nLOOKUP_TABLE default\n" + asc(40), "(1 to 4)")
    case("vtk/three-components.vtk", head % ("ASCII", "2 2 2") + "POINT_DATA 8\nSCALARS v float 3\nLOOKUP_TABLE default\n" + asc(24), "3 components")
    case("vtk/binary-cut.vtk", (head % ("BINARY", "2 2 2") + "POINT_DATA 8\nSCALARS v short\nLOOKUP_TABLE default\n").encode() + bytes(9), "truncated")
    case("vtk/only-vectors.vtk", head % ("ASCII", "2 2 2") + "POINT_DATA 8\nVECTORS vec float\n" + asc(24), "no SCALARS")
    case("vtk/missing-array.vtk", head % ("ASCII", "2 2 2") + "POINT_DATA 8\nSCALARS v float\nLOOKUP_TABLE default\n" + asc(8), "no scalar array named", args=["--array", "w"])
    case("vtk/field-zero-components.vtk", head % ("ASCII", "2 2 2") + "POINT_DATA 8\nFIELD f 1\na 0 8 float\n" + asc(8), "number of components")
    case("vtk/field-huge-tuples.vtk", head % ("ASCII", "2 2 2") + "POINT_DATA 8\nFIELD f 1\na 1 9999999999999999 float\n1 2\n", "number of tuples")
    case("vtk/unknown-keyword.vtk", head % ("ASCII", "2 2 2") + "POINT_DATA 8\nSPLINES s float\n", "unknown keyword 'SPLINES'")
    case("vtk/spacing-word.vtk", (head % ("ASCII", "2 2 2")).replace("SPACING 1 1 1", "SPACING 1 one 1"), "SPACING value")
    case("vtk/spacing-zero.vtk", (head % ("ASCII", "2 2 2")).replace("SPACING 1 1 1", "SPACING 1 1 0") + "POINT_DATA 8\nSCALARS v float\nLOOKUP_TABLE default\n" + asc(8), "spacing 0 along z")
    case("vtk/lut-size-huge.vtk", head % ("ASCII", "2 2 2") + "POINT_DATA 8\nLOOKUP_TABLE t 2000000000000\n1 2 3 4\n", "lookup table's size")
    case("vtk/ascii-out-of-range.vtk", head % ("ASCII", "2 2 2") + "POINT_DATA 8\nSCALARS v unsigned_char\nLOOKUP_TABLE default\n1 2 3 4 5 6 7 256\n", "not a valid unsigned_char")
    case("vtk/empty.vtk", b"", "is empty")


# ------------------------------------------------------------------ DICOM

def dicom_cases():
    px = mc.pack(mc.values(12, "int16"), "int16")

    def case(name, files, expect, target=None):
        """A single DICOM file is read with the rest of its folder (the
        series): each such case gets a folder of its own."""
        if isinstance(files, (bytes, str)):
            stem = name[:-4]
            files = {stem + "/" + os.path.basename(name): files}
            target = stem + "/" + os.path.basename(name)
        globals()["case"](name, files, expect, target=target)
    good = mc.dicom_file(4, 3, px)
    case("dicom/pixels-cut.dcm", good[:-5], "truncated")
    case("dicom/header-only.dcm", good[:200], "malformed")
    case("dicom/zero-bytes.dcm", b"", "not a DICOM file that GDCM can read")
    case("dicom/colour.dcm", mc.dicom_file(4, 3, bytes(36), bits=8, signed=False, spp=3, photometric="RGB"), "samples per pixel")
    case("dicom/frames-missing.dcm", mc.dicom_file(4, 3, px * 3, frames=5), "truncated")
    case("dicom/rle-corrupt.dcm", mc.dicom_file(4, 3, None, ts="1.2.840.10008.1.2.5", encapsulated=[b"\x01\0\0\0\x40\0\0\0" + bytes(60) + b"\x80" * 10]), "cannot decode its pixel data")
    co = mc.dicom_file(4, 3, px, ts="1.2.840.10008.1.2.1.99")
    case("dicom/deflate-corrupt.dcm", co[:-20] + b"\xff" * 20, "not a DICOM file that GDCM can read")
    same = {"dicom/same-position/%d.dcm" % k: mc.dicom_file(4, 3, px, ipp=(0, 0, 1), instance=k + 1) for k in range(2)}
    case("dicom/same-position", same, "same slice position", target="dicom/same-position")
    orient = {"dicom/orientations/0.dcm": mc.dicom_file(4, 3, px, ipp=(0, 0, 0), instance=1),
              "dicom/orientations/1.dcm": mc.dicom_file(4, 3, px, ipp=(0, 0, 1), instance=2, iop=(0, 1, 0, 1, 0, 0))}
    case("dicom/orientations", orient, "different orientations", target="dicom/orientations")
    degen = {"dicom/degenerate/%d.dcm" % k: mc.dicom_file(4, 3, px, ipp=(0, 0, k), instance=k + 1, iop=(1, 0, 0, 1, 0, 0)) for k in range(2)}
    case("dicom/degenerate", degen, "degenerate", target="dicom/degenerate")
    noipp = mc.dicom_file(4, 3, px, instance=2).replace(b"\x20\x00\x32\x00DS", b"\x20\x00\x33\x00DS")
    case("dicom/no-position", {"dicom/no-position/0.dcm": mc.dicom_file(4, 3, px, ipp=(0, 0, 0), instance=1),
                               "dicom/no-position/1.dcm": noipp}, "no ImagePositionPatient", target="dicom/no-position")
    sizes = {"dicom/sizes/0.dcm": mc.dicom_file(4, 3, px, ipp=(0, 0, 0), instance=1),
             "dicom/sizes/1.dcm": mc.dicom_file(3, 3, px[:18], ipp=(0, 0, 1), instance=2)}
    case("dicom/sizes", sizes, "unlike the series", target="dicom/sizes")
    mixed = {"dicom/mixed-frames/0.dcm": mc.dicom_file(4, 3, px, ipp=(0, 0, 0), instance=1),
             "dicom/mixed-frames/1.dcm": mc.dicom_file(4, 3, px * 2, frames=2, ipp=(0, 0, 1), instance=2)}
    case("dicom/mixed-frames", mixed, "multi-frame", target="dicom/mixed-frames")
    case("dicom/no-dicom-here", {"dicom/no-dicom-here/readme.txt": b"hello"}, "no DICOM files", target="dicom/no-dicom-here")
    case("dicom/magic-only.dcm", bytes(128) + b"DICM", "malformed")
    # A private OB element claiming 3.75 GiB before the pixel data: GDCM
    # allocates and zeroes what it claims, unless the reader's memory budget
    # (1 GiB + 32 x the series' bytes) stops it.
    at = good.index(b"\xe0\x7f\x10\x00")
    case("dicom/huge-element.dcm", good[:at] + struct.pack("<HH2sHI", 0x0029, 0x1010, b"OB", 0, 0xF0000000) + good[at:],
         "not a DICOM file that GDCM can read")


# ------------------------------------------------------------------ TIFF

def tiff_cases():
    pg = {"width": 5, "height": 4, "tname": "uint16", "data": mc.pack(mc.values(20, "uint16"), "uint16")}
    good = mc.tiff_file([pg])

    def patch_tag(data, tag, value, typ=3):
        """Set a SHORT/LONG tag's value in the first IFD of a little-endian TIFF."""
        b = bytearray(data)
        ifd = struct.unpack_from("<I", b, 4)[0]
        n = struct.unpack_from("<H", b, ifd)[0]
        for i in range(n):
            at = ifd + 2 + 12 * i
            t, ty = struct.unpack_from("<HH", b, at)
            if t == tag:
                if ty == 3:
                    struct.pack_into("<H", b, at + 8, value)
                else:
                    struct.pack_into("<I", b, at + 8, value)
                return bytes(b)
        raise KeyError(tag)
    case("tiff/rgb.tif", patch_tag(good, 277, 3), "3 components")
    case("tiff/12-bit.tif", patch_tag(good, 258, 12), "12-bit")
    case("tiff/half-float.tif", patch_tag(patch_tag(good, 258, 16), 339, 3), "format 3")
    case("tiff/complex.tif", patch_tag(good, 339, 6), "format 6")
    case("tiff/zero-width.tif", patch_tag(good, 256, 0), "not a readable TIFF file")
    case("tiff/huge-page.tif", patch_tag(patch_tag(good, 256, 60000), 257, 60000), "truncated")
    case("tiff/huge-tile.tif", mc.tiff_file([dict(pg, width=16, height=16, data=bytes(512), tile=(16, 16))]).replace(
        struct.pack("<HHII", 323, 3, 1, 16), struct.pack("<HHII", 323, 4, 1, 0x7ff0)), "more than the file can hold")
    case("tiff/huge-deflate.tif", patch_tag(patch_tag(mc.tiff_file([dict(pg, compression=8)]), 256, 60000), 257, 60000), "truncated")
    case("tiff/strip-offset-past.tif", patch_tag(good, 273, 10 ** 6), "truncated or cannot be decoded")
    z = zlib.compress(bytes(40))
    case("tiff/deflate-corrupt.tif", mc.tiff_file([dict(pg, compression=8, data=bytes(40))]).replace(z, z[:2] + b"\xff" * (len(z) - 2)),
         "cannot be decoded")
    case("tiff/compression-unknown.tif", patch_tag(good, 259, 4242), "4242")
    case("tiff/ifd-loop.tif", good[:4] + struct.pack("<I", 8) + good[8:], "not a readable TIFF file")
    case("tiff/empty.tif", b"", "not a readable TIFF file")
    case("tiff/png.tif", b"\x89PNG\r\n\x1a\n" + bytes(40), "bad magic number")
    two = {"tiff/stack-types/0.tif": good, "tiff/stack-types/1.tif": mc.tiff_file([dict(pg, tname="uint8", data=bytes(20))])}
    case("tiff/stack-types", two, "unlike", target="tiff/stack-types")
    bad = {"tiff/stack-broken/0.tif": good, "tiff/stack-broken/1.tif": good[:30]}
    case("tiff/stack-broken", bad, "not a readable TIFF file", target="tiff/stack-broken")


# ------------------------------------------------------------------ Voreen .vvd, .dat

def vvd_doc(raw='filename="d.raw" format="uint8" x="4" y="4" z="4"', meta=""):
    return ('<?xml version="1.0" ?>\n<VoreenData version="1"><Volumes><Volume>\n<RawData %s />\n'
            '<MetaData>%s</MetaData></Volume></Volumes></VoreenData>\n' % (raw, meta))


def data_case(folder):
    """A case writer for folder/name, a header beside the 64-byte data file
    folder/d.raw (plus any extra files)."""
    def v(name, text, expect, extra=None):
        files = {folder + "/d.raw": bytes(range(64)), folder + "/" + name: text}
        if extra:
            files.update(extra)
        case(folder + "/" + name, files, expect, target=folder + "/" + name)
    return v


def vvd_cases():
    v = data_case("vvd")
    v("root.vvd", '<VoreenVolume><Volumes/></VoreenVolume>', "not a Voreen volume description")
    v("no-rawdata.vvd", '<VoreenData><Volumes><Volume/></Volumes></VoreenData>', "no Volume with a RawData")
    v("zero-dim.vvd", vvd_doc('filename="d.raw" format="uint8" x="0" y="4" z="4"'), "invalid dimension 0")
    v("negative-dim.vvd", vvd_doc('filename="d.raw" format="uint8" x="4" y="-4" z="4"'), "invalid dimension -4")
    v("fraction-dim.vvd", vvd_doc('filename="d.raw" format="uint8" x="4" y="4" z="2.5"'), "invalid dimension 2.5")
    v("huge-dim.vvd", vvd_doc('filename="d.raw" format="uint8" x="1e20" y="4" z="4"'), "invalid dimension")
    v("missing-dim.vvd", vvd_doc('filename="d.raw" format="uint8" x="4" y="4"'), "(missing)")
    v("lying-dims.vvd", vvd_doc('filename="d.raw" format="uint16" x="100000" y="100000" z="100000"'), "truncated")
    v("overflow-dims.vvd", vvd_doc('filename="d.raw" format="double" x="9000000000000000" y="9000000000000000" z="9000000000000000"'), "absurdly large")
    v("type.vvd", vvd_doc('filename="d.raw" format="complex64" x="4" y="4" z="4"'), "complex64")
    v("no-filename.vvd", vvd_doc('format="uint8" x="4" y="4" z="4"'), "needs filename")
    v("spacing-words.vvd", vvd_doc(meta='<MetaItem name="Spacing" type="Vec3MetaData"><value x="a" y="1" z="1"/></MetaItem>'), "Spacing value")
    v("spacing-zero.vvd", vvd_doc(meta='<MetaItem name="Spacing" type="Vec3MetaData"><value x="1" y="1" z="0"/></MetaItem>'), "spacing 0 along z")
    v("data-folder.vvd", vvd_doc('filename="sub" format="uint8" x="4" y="4" z="4"'), "not a regular file", {"vvd/sub/x": b""})
    v("cut.vvd", vvd_doc()[:50], "not well-formed XML")
    v("entity.vvd", '<!DOCTYPE r [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">'
                    '<!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;">]><VoreenData>&c;</VoreenData>', "no Volume")
    v("empty-filename.vvd", vvd_doc('filename="" format="uint8" x="4" y="4" z="4"'), "empty data file")


def dat_cases():
    v = data_case("dat")
    base = "ObjectFileName: d.raw\nResolution: 4 4 4\nFormat: UCHAR\n"
    v("zero-res.dat", base.replace("4 4 4", "0 4 4"), "not three positive integers")
    v("negative-res.dat", base.replace("4 4 4", "4 -4 4"), "not three positive integers")
    v("fraction-res.dat", base.replace("4 4 4", "4 4 2.5"), "not three positive integers")
    v("words-res.dat", base.replace("4 4 4", "four 4 4"), "not three numbers")
    v("two-res.dat", base.replace("4 4 4", "4 4"), "not three numbers")
    v("lying-res.dat", base.replace("4 4 4", "100000 100000 100000"), "truncated")
    v("overflow-res.dat", base.replace("4 4 4", "9000000000000000 9000000000000000 9000000000000000"), "absurdly large")
    v("format.dat", base.replace("UCHAR", "HALF"), "Format 'HALF'")
    v("byteorder.dat", base + "ByteOrder: PDP\n", "neither LittleEndian nor BigEndian")
    v("offset-negative.dat", base + "ByteOffset: -1\n", "not a byte count")
    v("offset-past.dat", base + "ByteOffset: 100\n", "after the offset")
    v("model.dat", base + "ObjectModel: RGBA\n", "ObjectModel RGBA")
    v("binary.dat", b"ObjectFileName: d.raw\n\0\0\0", "binary data")
    v("no-colon.dat", base + "just words\n", "Key: value")
    v("empty-name.dat", base.replace("d.raw", ""), "ObjectFileName")
    v("missing-raw.dat", base.replace("d.raw", "nowhere/gone.raw"), "gone.raw")
    v("spacing-inf.dat", base + "SliceThickness: 1 inf 1\n", "not three numbers")
    v("spacing-negative.dat", base + "SliceThickness: 1 -1 1\n", "spacing -1 along y")


# ------------------------------------------------------------------ NRRD, MetaImage (beyond test_readers) and cross-format

def cross_cases():
    nrrd = b"NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n" + bytes(8)
    mha = b"NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n" + bytes(8)
    nii = mc.nifti1_header((2, 2, 2), "uint8") + bytes(4) + bytes(8)
    vtk = "# vtk DataFile Version 3.0\nx\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 2 2 2\nPOINT_DATA 8\nSCALARS v float\nLOOKUP_TABLE default\n1 2 3 4 5 6 7 8\n"
    vti = mc.vti_doc(vti_piece(ascii_array(list(range(8))), extent="0 1 0 1 0 1"), extent="0 1 0 1 0 1")
    png = b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR" + bytes(30)
    case("cross/mha-as.nrrd", mha[:mha.index(b"LOCAL")] + b"d.raw\n", "not a NRRD file")
    case("cross/nrrd-as.mha", nrrd, "is not 'Key = Value'")
    case("cross/vtk-as.nii", vtk, "not a NIfTI or ANALYZE file")
    case("cross/vtk-as.vti", vtk, "not well-formed XML")
    case("cross/vti-as.vtk", vti, "not a VTK legacy file")
    case("cross/png-as.tif", png, "not a readable TIFF")
    case("cross/nii-as.dcm", {"cross/nii-as/nii-as.dcm": nii}, "not a DICOM file that GDCM can read", target="cross/nii-as/nii-as.dcm")
    case("cross/vti-as.vvd", vti, "not a Voreen volume description")
    case("cross/vvd-as.dat", vvd_doc(), "Key: value")
    case("cross/nrrd-as.dat", nrrd, "holds binary data")
    case("cross/garbage.xyz", bytes(range(256)), "unknown volume format")
    case("cross/text-no-ext", "hello world\n", "unknown volume format")
    case("cross/headerless.raw", bytes(64), "headerless raw")
    case("cross/folder.nrrd", {"cross/folder.nrrd/x": b""}, "holds no DICOM files", target="cross/folder.nrrd")
    case("cross/empty-folder", {"cross/empty-folder/.keep": b""}, "no DICOM files", target="cross/empty-folder")
    for ext in ("nrrd", "nhdr", "mha", "mhd", "nii", "vti", "vtk", "tif", "vvd", "dat", "dcm"):
        case("cross/missing.%s" % ext, {}, "cannot open", target="cross/missing.%s" % ext)
    for ext in ("nrrd", "mha", "dat", "vvd"):
        case("cross/empty.%s" % ext, b"", {"nrrd": "not a NRRD file", "mha": "no ElementDataFile", "dat": "not a raw-volume header",
                                           "vvd": "not well-formed XML"}[ext])
    # Detached headers whose data file is missing, a folder, or itself a header.
    case("cross/nhdr-missing-data.nhdr", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: gone.raw\n", "gone.raw")
    case("cross/mhd-missing-data.mhd", "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = gone.raw\n", "gone.raw")
    case("cross/mhd-folder-data.mhd", {"cross/mhd-folder-data.mhd": "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = sub\n",
                                       "cross/sub/x": b""}, "is a folder", target="cross/mhd-folder-data.mhd")
    case("cross/mhd-self-data.mhd", "NDims = 3\nDimSize = 64 64 64\nElementType = MET_UCHAR\nElementDataFile = mhd-self-data.mhd\n", "truncated")
    case("cross/nhdr-gzip-corrupt.nhdr", {"cross/nhdr-gzip-corrupt.nhdr": "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: gzip\ndata file: corrupt.gz\n",
                                          "cross/corrupt.gz": b"\x1f\x8b\x08\x00\0\0\0\0\0\x03" + bytes(range(40))}, "cannot read its gzip voxel data", target="cross/nhdr-gzip-corrupt.nhdr")
    case("cross/nrrd-gzip-bomb.nrrd", b"NRRD0004\ntype: double\ndimension: 3\nsizes: 500 500 500\nendian: little\nencoding: gzip\n\n" + gz(bytes(1000)), "cannot hold")
    case("cross/nrrd-hex-short.nrrd", b"NRRD0004\ntype: uint8\ndimension: 3\nsizes: 10 10 10\nencoding: hex\n\n" + b"00" * 400, "cannot hold")
    case("cross/nrrd-ascii-lie.nrrd", b"NRRD0004\ntype: float\ndimension: 3\nsizes: 1000 1000 1000\nencoding: ascii\n\n1 2 3\n", "cannot hold")
    case("cross/mha-zlib-lie.mha", b"NDims = 3\nDimSize = 1000 1000 100\nElementType = MET_UCHAR\nCompressedData = True\nElementDataFile = LOCAL\n" +
         zlib.compress(bytes(1000)), "cannot hold")
    case("cross/mha-zlib-bomb.mha", b"NDims = 3\nDimSize = 2000 2000 2000\nElementType = MET_DOUBLE\nCompressedData = True\nElementDataFile = LOCAL\n" +
         zlib.compress(bytes(1000)), "cannot hold")
    case("cross/nrrd-list-nul.nhdr", b"NRRD0004\ntype: uint8\ndimension: 3\nsizes: 16 32 2\nencoding: raw\ndata file: LIST\ns0.raw\n\n\0\1\2\n",
         "LIST of data files contains a NUL byte")
    case("cross/nrrd-list-no-newline.nhdr", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 16 32 2\nencoding: raw\ndata file: LIST\ns0.raw\ns1.raw",
         "does not end with a newline")
    case("cross/nrrd-list-first.nhdr", "NRRD0004\ndata file: LIST\ns0.raw\ntype: uint8\ndimension: 3\n", "comes before \"dimension\"")
    case("cross/nrrd-magic-line.nrrd", b"NRRD0002nan\n\x08int8\x07", "first line is not NRRD000x")
    case("cross/nrrd-4d.nrrd", b"NRRD0004\ntype: uint8\ndimension: 4\nsizes: 2 2 2 2\nencoding: raw\n\n" + bytes(16), "2 components")
    case("cross/nrrd-vector.nrrd", b"NRRD0004\ntype: uint8\ndimension: 3\nsizes: 3 2 2\nkinds: RGB-color domain domain\nencoding: raw\n\n" + bytes(12), "components")


# ------------------------------------------------------------------ transfer functions and scenes

def tf_cases():
    vol = "tf/v.nrrd"
    volume = {vol: b"NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n" + bytes(range(8))}

    def t(name, text, expect):
        files = dict(volume)
        files["tf/" + name] = text
        case("tf/" + name, files, expect, target=vol, cmd="render", args=["--tf", "@tf/" + name])
    t("invalid.json", '{"RGBPoints": [0, 0, 0, 0,', "not valid JSON")
    t("no-rgb.json", '{"Points": [0, 0, 0.5, 0]}', "no \"RGBPoints\"")
    t("rgb-count.json", '{"RGBPoints": [0, 0, 0]}', "multiple of 4")
    t("rgb-string.json", '{"RGBPoints": [0, 0, "red", 0]}', "not a finite number")
    t("rgb-huge.json", '{"RGBPoints": [0, 0, 0, 1e999]}', "not a finite number")
    t("rgb-not-array.json", '{"RGBPoints": 5}', "not an array")
    t("points-count.json", '{"RGBPoints": [0, 0, 0, 0], "Points": [0, 1]}', "multiple of 4")
    t("empty-list.json", "[]", "no colour-map object")
    t("empty.json", "", "not valid JSON")
    t("short.vp", "1\n1\n0.9\n0.1\n", "has 9 lines")
    t("count-lies.vp", "1\n1\n0.9\n0.1\n0.2\n10\n8 0 0 1 1\n2 0 1\n8 0 0 0 0 1 1 1 1\n", "says 8 numbers follow but 4 do")
    t("negative-count.vp", "1\n1\n0.9\n0.1\n0.2\n10\n-4 0 0 1 1\n2 0 1\n8 0 0 0 0 1 1 1 1\n", "negative count")
    t("count-huge.vp", "1\n1\n0.9\n0.1\n0.2\n10\n99999999999999999999999 0 0\n2 0 1\n8 0 0 0 0 1 1 1 1\n", "impossibly large count")
    t("word.vp", "1\n1\n0.9\n0.1\n0.2\n10\n4 0 zero 1 1\n2 0 1\n8 0 0 0 0 1 1 1 1\n", "not a finite number")
    t("no-property.xml", "<MRML><Other/></MRML>", "no VolumeProperty")
    t("broken.xml", "<MRML><VolumeProperty scalarOpacity=\"4 0 0 1 1\"", "not valid XML")
    t("property-missing-attr.xml", '<VolumeProperty name="x" scalarOpacity="4 0 0 1 1"/>', "no colorTransfer")
    files = dict(volume)
    files["tf/presets.xml"] = '<MRML><VolumeProperty name="A" scalarOpacity="4 0 0 1 1" colorTransfer="8 0 0 0 0 1 1 1 1"/></MRML>'
    case("tf/presets-name", files, "no VolumeProperty named 'Nope'", target=vol, cmd="render", args=["--tf", "@tf/presets.xml#Nope"])
    case("tf/missing.json", volume, "cannot open the transfer-function file", target=vol, cmd="render", args=["--tf", "@tf/missing.json"])


def scene_cases():
    vol = "scene/v.nrrd"
    volume = {vol: b"NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n" + bytes(range(8))}

    def s(name, text, expect):
        files = dict(volume)
        files["scene/" + name] = text
        case("scene/" + name, files, expect, target="scene/" + name, cmd="render-scene")
    s("array.json", '[1, 2]', "not a JSON object")
    s("invalid.json", '{"input": "v.nrrd", ', "not a JSON object")
    s("flag.json", '{"input": "v.nrrd", "output": "o.png", "alpha": 1}', "must be true or false")
    s("object.json", '{"input": "v.nrrd", "output": "o.png", "view": {"az": 1}}', "must be a number, a string or a list")
    s("nested.json", '{"input": "v.nrrd", "scene": "other.json"}', "cannot be set inside a scene")
    s("mixed-list.json", '{"input": "v.nrrd", "output": "o.png", "view": [1, "x"]}', "list of numbers")
    s("empty.json", "", "not a JSON object")
    case("scene/missing.json", volume, "cannot open scene", target="scene/missing.json", cmd="render-scene")


# ------------------------------------------------------------------ hostile headers (long lines, wrapped sizes, spacings)

def hostile_cases():
    head = b"NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\n"
    # Teem quotes header lines in its messages through a fixed buffer of
    # about a kilobyte: a long line must be refused before Teem sees it.
    case("nrrd/long-line.nrrd", head + b"x" * 2000 + b"\nencoding: raw\n\n" + bytes(8), "at most 512 bytes")
    case("nrrd/long-content.nrrd", head + b"content: " + b"c" * 1200 + b"\nencoding: raw\n\n" + bytes(8), "at most 512 bytes")
    case("nrrd/long-data-file.nhdr", head + b"encoding: raw\ndata file: " + b"a" * 5000 + b"\n", "at most 512 bytes")
    case("nrrd/long-list-entry.nhdr", head + b"encoding: raw\ndata file: LIST\n" + b"s" * 3000 + b"\n", "at most 512 bytes")
    case("nrrd/merged-payload.nrrd", head + b"encoding: raw\n" + bytes(range(11, 256)) * 8, "at most 512 bytes")
    case("nrrd/long-data-path.nhdr", head + b"encoding: raw\ndata file: " + b"/".join([b"d" * 100] * 4) + b"/x.raw\n", "at most 384 bytes")
    # "block size" on a type that is not block: Teem fails after it has
    # closed the file that holds the attached data.
    case("nrrd/block-size.nrrd", head + b"encoding: raw\nblock size: 7\n\n" + bytes(8), "not block")
    case("nrrd/block-size-detached.nhdr", {"nrrd/block-size-detached.nhdr": head + b"encoding: raw\nblock size: 7\ndata file: bs.raw\n",
                                           "nrrd/bs.raw": bytes(8)}, "not block", target="nrrd/block-size-detached.nhdr")
    case("nrrd/spacing-subnormal.nrrd", head + b"spacings: 1e-45 1 1\nencoding: raw\n\n" + bytes(8), "below")
    case("nrrd/spacing-huge.nrrd", head + b"spacings: 1e300 1 1\nencoding: raw\n\n" + bytes(8), "reaches beyond")
    vtk = "# vtk DataFile Version 3.0\nx\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS %s\nSPACING %s\nPOINT_DATA 8\nSCALARS v float\nLOOKUP_TABLE default\n1 2 3 4 5 6 7 8\n"
    case("vtk/dims-product-2-64.vtk", vtk % ("2097152 2097152 4194304", "1 1 1"), "absurdly large")
    case("vtk/dims-product-2-93.vtk", vtk % ("2147483648 2147483648 2147483648", "1 1 1"), "absurdly large")
    case("vtk/dims-long-word.vtk", vtk % ("2" + "0" * 70 + "x 2 2", "1 1 1"), "longer than")
    case("vtk/spacing-minus-1e308.vtk", vtk % ("2 2 2", "-1e308 1 1"), "reaches beyond")
    case("vtk/spacing-subnormal.vtk", vtk % ("2 2 2", "1e-45 1 1"), "below")
    case("vtk/ascii-long-value.vtk", (vtk % ("2 2 2", "1 1 1")).replace("1 2 3 4", "1" + "0" * 80 + " 2 3 4"), "not a valid float")
    case("vtk/field-values-wrap.vtk", (vtk % ("2 2 2", "1 1 1")).split("SCALARS")[0] + "FIELD f 1\na 1048576 1125899906842624 float\n1\n",
         "absurdly large")
    mhd = "NDims = 3\nDimSize = 2 2 2\nElementSpacing = %s\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n"
    case("mhd/spacing-subnormal.mha", (mhd % "1 1e-40 1").encode() + bytes(8), "below")
    case("mhd/spacing-huge.mha", (mhd % "1 1 1e300").encode() + bytes(8), "reaches beyond")
    case("mhd/dims-trailing-junk.mha", (mhd % "1 1 1").replace("DimSize = 2 2 2", "DimSize = 2 2 2x").encode() + bytes(8), "whole numbers")
    case("mhd/dims-overflow.mha", (mhd % "1 1 1").replace("DimSize = 2 2 2", "DimSize = 2 2 99999999999999999999").encode() + bytes(8),
         "absurdly large")
    # Numbers are read whole: "1x" is not 1.
    case("nrrd/pattern-step-junk.nhdr", head + b"encoding: raw\ndata file: p%d.raw 1 2 1x\n", "MIN MAX STEP")
    case("mhd/pattern-step-junk.mhd", "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = p%d.raw 1 2 1x\n",
         "MIN MAX STEP")
    dat = "ObjectFileName: %s\nResolution: 2 2 2\nFormat: UCHAR\n"
    case("dat/long-name.dat", dat % ("n" * 5000), "longer than")
    case("dat/long-format.dat", {"dat/long-format.dat": (dat % "lf.raw").replace("UCHAR", "UCHAR" + "R" * 100), "dat/lf.raw": bytes(8)},
         "not one umbra holds", target="dat/long-format.dat")
    case("dat/resolution-overflow.dat", (dat % "x.raw").replace("2 2 2", "1e400 2 2"), "not three numbers")


def component_cases():
    """Multi-component files read with --component: too short for all
    their components, absurd component counts, a components axis where
    none may be."""
    comp = ["--component", "0"]
    nrrd = "NRRD0004\ntype: uint8\ndimension: 4\nsizes: %s\nkinds: %s\nencoding: raw\n\n"
    case("components/nrrd-cut.nrrd", nrrd % ("3 4 4 4", "vector domain domain domain") + "x" * 100, "truncated",
         args=comp)
    case("components/nrrd-last-cut.nrrd", nrrd % ("4 4 4 3", "domain domain domain RGB-color") + "x" * 100,
         "truncated", args=comp)
    case("components/nrrd-middle.nrrd", nrrd % ("4 3 4 4", "domain vector domain domain") + "x" * 192,
         "first or the last axis", args=comp)
    case("components/nrrd-no-choice.nrrd", nrrd % ("3 4 4 4", "RGB-color domain domain domain") + "x" * 192,
         "choose one with --component")
    case("components/nrrd-huge.nrrd", nrrd % ("8 10000 10000 10000", "list domain domain domain") + "x" * 64,
         "tuples", args=comp)
    body = mc.pack(mc.values(12, "float32"), "float32")
    vec = mc.nifti1_header((3, 2, 2, 1, 3), "float32") + bytes(4)
    case("components/nifti-cut.nii", vec + body * 2, "truncated", args=comp)
    case("components/nifti-no-choice.nii", vec + body * 3, "choose one with --component")
    case("components/nifti-absurd.nii", mc.nifti1_header((32767, 32767, 32767, 1, 32767), "float64") + bytes(4) + body,
         "absurdly large", args=comp)
    case("components/nifti-range.nii", vec + body * 3, "--component 3 does not exist", args=["--component", "3"])
    # a page of one sample per pixel relabelled as three: the file holds a third of the data
    tiff = mc.tiff_file([{"width": 64, "height": 64, "tname": "uint16",
                          "data": mc.pack(mc.values(4096, "uint16"), "uint16")}])
    b = bytearray(tiff)
    ifd = struct.unpack_from("<I", b, 4)[0]
    for i in range(struct.unpack_from("<H", b, ifd)[0]):
        if struct.unpack_from("<H", b, ifd + 2 + 12 * i)[0] == 277:
            struct.pack_into("<H", b, ifd + 2 + 12 * i + 8, 3)
    case("components/tiff-cut.tif", bytes(b), "truncated", args=comp)
    vti = ('<?xml version="1.0"?>\n<VTKFile type="ImageData" version="1.0" byte_order="LittleEndian">\n'
           '  <ImageData WholeExtent="0 2 0 1 0 1" Origin="0 0 0" Spacing="1 1 1">\n'
           + vti_piece(ascii_array(list(range(24)), extra=' NumberOfComponents="3"')) + '  </ImageData>\n</VTKFile>\n')
    case("components/vti-cut.vti", vti, "values", args=comp)


GENERATORS = (raw_cases, nifti_cases, vti_cases, vtk_cases, dicom_cases, tiff_cases, vvd_cases, dat_cases,
              cross_cases, component_cases, hostile_cases, tf_cases, scene_cases)


def write_all(root):
    if os.path.isdir(root):
        shutil.rmtree(root)
    os.makedirs(root)
    for gen in GENERATORS:
        gen()
    # The fixed data files of detached headers.
    for name, files, target, cmd, args, expect in CASES:
        for rel, data in files.items():
            p = os.path.join(root, rel)
            os.makedirs(os.path.dirname(p), exist_ok=True)
            if os.path.basename(rel) == ".keep":
                continue
            with open(p, "wb") as f:
                f.write(data)
    with open(os.path.join(root, "cases.tsv"), "w") as f:
        f.write("# case\tcommand\tfile\targuments\texpected text in the one-line error\n")
        for name, files, target, cmd, args, expect in CASES:
            f.write("%s\t%s\t%s\t%s\t%s\n" % (name, cmd, target, " ".join(args), expect))


def check_one(umbra, root, index, name, target, cmd, args, expect):
    """'' if the case passes, else why not."""
    sanitizer_words = ("Sanitizer", "runtime error", "LeakSanitizer", "Segmentation", "Aborted")
    if True:
        path = os.path.join(root, target)
        args = [os.path.join(root, a[1:]) if a.startswith("@") else a for a in args]
        out_png = os.path.join(root, "out-%d.png" % index)
        if cmd == "info":
            argv = [umbra, "info", path] + args
            named = path
        elif cmd == "render":
            argv = [umbra, "render", path, "-o", out_png, "--size", "8x8", "--quiet"] + args
            named = args[args.index("--tf") + 1].split("#")[0]
        else:   # render-scene
            argv = [umbra, "render", "--scene", path, "-o", out_png, "--size", "8x8"]
            named = path
        try:
            p = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=120)
        except subprocess.TimeoutExpired:
            return "FAILED %s: timed out" % name
        err = p.stderr.decode(errors="replace")
        lines = [l for l in err.split("\n") if l]
        why = []
        if p.returncode != 1:
            why.append("exit status %d (want 1)" % p.returncode)
        if p.stdout:
            why.append("printed on stdout")
        if len(lines) != 1:
            why.append("%d lines on stderr (want 1)" % len(lines))
        if named not in err:
            why.append("the message does not name %s" % named)
        # What the DICOM reader child last said is quoted after "its last
        # message:": a sanitizer report there is the child's (under the
        # sanitizers the child has no memory budget, so GDCM's absurd
        # allocation ends it, as bad_load.c notes), not umbra's own.
        own = err.split("; its last message:")[0]
        child_oom = name.startswith("dicom/huge-element") and "AddressSanitizer: out-of-memory" in err
        if expect and expect not in err and not child_oom:
            why.append("the message does not say '%s'" % expect)
        if any(w in own for w in sanitizer_words):
            why.append("a crash or sanitizer report")
        if glob.glob(out_png + "*"):
            why.append("an output image (or its temporary file) was left")
        if why:
            return "FAILED %s: %s\n  $ %s\n  %s" % (name, "; ".join(why), " ".join(argv), err.strip().replace("\n", "\n  "))
        if os.environ.get("UMBRA_BAD_VERBOSE"):
            print("ok %s: %s" % (name, lines[0]))
        return ""


def check(umbra, root):
    jobs = max(1, min(4, os.cpu_count() or 1))
    with concurrent.futures.ThreadPoolExecutor(jobs) as pool:
        results = list(pool.map(lambda ic: check_one(umbra, root, ic[0], ic[1][0], *ic[1][2:]), enumerate(CASES)))
    fails = [r for r in results if r]
    for r in fails:
        print(r)
    print("bad inputs: %d passed, %d failed" % (len(CASES) - len(fails), len(fails)))
    return 1 if fails else 0


def main():
    if len(sys.argv) == 2:
        write_all(sys.argv[1])
        print("make_bad: %d cases in %s" % (len(CASES), sys.argv[1]))
        return 0
    if len(sys.argv) == 4 and sys.argv[1] == "--check":
        write_all(sys.argv[3])
        return check(sys.argv[2], sys.argv[3])
    sys.exit(__doc__)


if __name__ == "__main__":
    sys.exit(main())
