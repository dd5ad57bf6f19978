#!/usr/bin/env python3
"""check_png.py FILE... -- exit 1 unless every FILE is a whole, valid PNG:
the signature, every chunk's CRC, an IHDR first with a non-zero size, IDAT
that inflates to height rows of the stated width, and IEND last."""
import struct
import sys
import zlib


def check(path):
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        return "no PNG signature"
    pos, chunks, idat = 8, [], b""
    while pos < len(data):
        if pos + 12 > len(data):
            return "truncated chunk"
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if len(body) != n or pos + 12 + n > len(data):
            return "truncated chunk"
        (crc,) = struct.unpack(">I", data[pos + 8 + n:pos + 12 + n])
        if zlib.crc32(kind + body) != crc:
            return "bad CRC in " + kind.decode("latin-1")
        chunks.append((kind, body))
        if kind == b"IDAT":
            idat += body
        pos += 12 + n
    if not chunks or chunks[0][0] != b"IHDR" or chunks[-1][0] != b"IEND":
        return "IHDR not first or IEND not last"
    w, h, depth, ctype = struct.unpack(">IIBB", chunks[0][1][:10])
    channels = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}.get(ctype)
    if not w or not h or not channels:
        return "bad IHDR"
    rows = zlib.decompress(idat)
    if len(rows) != h * (1 + (w * channels * depth + 7) // 8):
        return "pixel data does not match %dx%d" % (w, h)
    return None


bad = 0
for path in sys.argv[1:]:
    try:
        err = check(path)
    except (OSError, zlib.error, struct.error) as e:
        err = str(e)
    if err:
        print("%s: %s" % (path, err), file=sys.stderr)
        bad = 1
sys.exit(bad if sys.argv[1:] else 2)
