"""mutators.py -- the ways campaign.py damages a file: byte flips and
truncation (within the first few hundred kB of a big file), a header
field's value changed by name (as fuzz/mutator.c does for libFuzzer), a long
line, and payloads changed behind their decompressor (NRRD gzip, MetaImage
zlib, VTI zlib blocks inline in base64 or appended raw, .nii.gz) so that the
code past zlib sees bytes that pass its checks. Every function takes a
random.Random and the file's bytes and returns (kind, new bytes), or None
when it does not apply."""
import base64
import gzip
import re
import struct
import zlib

HEAD = 256 * 1024          # bytes of a big file that flips may touch
PLAIN_MAX = 64 << 20        # inflate no further (the frog is 32 MB)

# Values at the edges of int32/uint32/int64/uint64 and float/double,
# non-finite and denormal, and of the wrong kind.
SPECIAL = ["0", "-0", "-1", "1", "2147483647", "2147483648", "-2147483648", "4294967295", "4294967296",
           "4294967297", "9223372036854775807", "9223372036854775808", "18446744073709551615",
           "18446744073709551616", "65536", "1e9", "1e30", "3.5e38", "1e308", "1e309", "-1e309", "1e-45",
           "1e-320", "inf", "-inf", "nan", "NaN", "-nan", "0.5", "99999999999999999999999"]
WRONG = ["", " ", "abc", "-", ".", "1,2", "(1,2,3)", "(nan,0,0)", "none", "0x", "1e", "\"", "%s%s%n",
         "../../../../etc/passwd", "/dev/zero", "/", ".", "LIST", "LOCAL", "True", "raw", "gzip",
         "MET_DOUBLE", "double", "\t", "<", "&#0;"]


def long_value(rng, old=b""):
    n = rng.choice([1000, 4096, 5000, 20000, 65536, 100000])
    if old and rng.random() < 0.5:
        return (old * (n // max(1, len(old)) + 1))[:n]
    return bytes([rng.choice(b"9a0 ./x%-")]) * n


def new_value(rng, old):
    r = rng.random()
    if r < 0.35:
        return rng.choice(SPECIAL).encode()
    if r < 0.55:
        return rng.choice(WRONG).encode()
    if r < 0.7:
        return long_value(rng, old)
    toks = old.split(b" ")
    if toks:
        toks[rng.randrange(len(toks))] = rng.choice(SPECIAL).encode()
    return b" ".join(toks)


# ---------------------------------------------------------------- bytes

def flip(rng, data):
    if not data:
        return None
    b = bytearray(data)
    lim = min(len(b), HEAD)
    for _ in range(rng.choice([1, 2, 4, 16, 64])):
        i = rng.randrange(lim)
        b[i] = rng.randrange(256) if rng.random() < 0.5 else b[i] ^ (1 << rng.randrange(8))
    return "flip", bytes(b)


def truncate(rng, data):
    if len(data) < 2:
        return None
    # Mostly inside the header or just past it, where readers decide sizes.
    cut = rng.randrange(min(len(data), 4096)) if rng.random() < 0.6 else rng.randrange(len(data))
    return "truncate", data[:cut]


# ---------------------------------------------------------------- text headers

def text_header_end(data, fmt):
    """Where the text header ends: NRRD's blank line, MetaImage's
    ElementDataFile line, else the first line with a byte no text has."""
    i = 0
    while i < len(data):
        e = data.find(b"\n", i)
        e = len(data) if e < 0 else e
        line = data[i:e].rstrip(b"\r")
        if re.search(rb"[\x00-\x08\x0e-\x1f]", line) and fmt != "xml":
            return i
        if fmt == "nrrd" and not line and data.startswith(b"NRRD"):
            return min(e + 1, len(data))
        if fmt == "mhd" and line.startswith(b"ElementDataFile"):
            return min(e + 1, len(data))
        i = e + 1
    return len(data)


def fields(head, fmt):
    """(start, end, value start, value end) of each field of a header."""
    out = []
    if fmt == "xml":
        for m in re.finditer(rb'([A-Za-z_:.][A-Za-z0-9_:.]*)="([^"]*)"', head):
            out.append((m.start(), m.end(), m.start(2), m.end(2)))
        return out
    sep = {"nrrd": rb":=?\s*", "dat": rb":\s*", "mhd": rb"=\s*", "vtk": rb" +"}[fmt]
    for m in re.finditer(rb"[^\n]+", head):
        line = m.group(0).rstrip(b"\r")
        s = re.search(sep, line)
        v = m.start() + (s.end() if s else 0)
        out.append((m.start(), m.start() + len(line), v, m.start() + len(line)))
    return out


def header_field(rng, data, fmt):
    end = text_header_end(data, fmt)
    head, tail = data[:end], data[end:]
    fs = fields(head, fmt)
    if not fs:
        return None
    s, e, vs, ve = rng.choice(fs)
    r = rng.random()
    if r < 0.1:
        return "field-missing", head[:s] + head[e:] + tail
    if r < 0.2:
        sep = b" " if fmt == "xml" else b"\n"
        dup = head[s:vs] + (new_value(rng, head[vs:ve]) if rng.random() < 0.5 else head[vs:ve])
        return "field-duplicated", head[:e] + sep + dup + head[e:] + tail
    return "field-value", head[:vs] + new_value(rng, head[vs:ve]) + head[ve:] + tail


def long_line(rng, data, fmt):
    end = text_header_end(data, fmt)
    if fmt == "xml":
        at = data.find(b">", 0, end) + 1
        if at <= 0:
            return None
        return "long-line", data[:at] + b"\n<!-- " + long_value(rng) + b" -->\n" + data[at:]
    lines = [m.end() for m in re.finditer(rb"\n", data[:end])]
    if not lines:
        return None
    at = rng.choice(lines[:-1] or lines)      # not past the header's last line
    return "long-line", data[:at] + long_value(rng) + b"\n" + data[at:]


# ---------------------------------------------------------------- payloads

def plain_mutation(rng, plain):
    """The inflated bytes: flipped, cut or grown (sizes the header no longer
    agrees with), mostly in their first few hundred kB."""
    r = rng.random()
    if r < 0.25:
        return plain[:rng.randrange(len(plain) + 1)]
    if r < 0.35:
        return plain + bytes([rng.randrange(256)]) * rng.choice([1, 100, 65536])
    b = bytearray(plain)
    for _ in range(rng.choice([1, 8, 64, 512])):
        if not b:
            break
        i = rng.randrange(min(len(b), HEAD))
        b[i] = rng.randrange(256)
    return bytes(b)


def inflate(data, wbits):
    d = zlib.decompressobj(wbits)
    out = d.decompress(data, PLAIN_MAX)
    return out, len(data) - len(d.unused_data) if d.eof else None


def gzip_payload(rng, data, fmt):
    """NRRD encoding gzip after the blank line, MetaImage LOCAL compressed
    data after the ElementDataFile line; or a whole .gz / zlib file (.zraw,
    .nii.gz) when fmt is 'gz' or 'zlib'."""
    if fmt in ("gz", "zlib"):
        start = 0
    else:
        start = text_header_end(data, fmt)
        head = data[:start]
        if fmt == "nrrd" and not re.search(rb"encoding:\s*gz", head):
            return None
        if fmt == "mhd" and not (b"LOCAL" in head and re.search(rb"CompressedData\s*=\s*True", head)):
            return None
    try:
        plain, used = inflate(data[start:], 47 if fmt != "zlib" else 15)
    except zlib.error:
        return None
    if used is None:
        used = len(data) - start
    plain = plain_mutation(rng, plain)
    if fmt in ("nrrd", "gz"):
        packed = gzip.compress(plain, compresslevel=1, mtime=0)
    else:
        packed = zlib.compress(plain, 1)
    return "payload-" + ("gzip" if fmt in ("nrrd", "gz") else "zlib"), data[:start] + packed + data[start + used:]


def nifti_gz(rng, data):
    """A .nii.gz: inflate, change a binary header field (dims, datatype,
    vox_offset, pixdim, scl_slope) to an edge value, recompress."""
    try:
        plain, _ = inflate(data, 47)
    except zlib.error:
        return None
    if len(plain) < 348:
        return None
    b = bytearray(plain)
    big = struct.unpack("<i", b[:4])[0] != 348
    e = ">" if big else "<"
    off, code = rng.choice([(40, "h"), (42, "h"), (44, "h"), (46, "h"), (70, "h"), (72, "h"),
                            (76, "f"), (80, "f"), (84, "f"), (88, "f"), (108, "f"), (112, "f"), (116, "f")])
    if code == "h":
        v = rng.choice([0, -1, 1, 7, 8, 32767, -32768, 2, 4, 16, 64, 128, 1536, 2304])
    else:
        v = float(rng.choice(["nan", "inf", "-inf", "1e-45", "0", "-1", "3.4e38", "1e30", "2147483648",
                              "4294967296", "9.3e18", "1e-30", "348", "351", "65536"]))
    struct.pack_into(e + code, b, off, v)
    return "nifti-field", gzip.compress(bytes(b), compresslevel=1, mtime=0)


def _vtk_blocks(hdr, blocks, w, order):
    f = order + ("Q" if w == 8 else "I")
    n = struct.unpack_from(f, hdr, 0)[0]
    sizes = [struct.unpack_from(f, hdr, (3 + k) * w)[0] for k in range(n)]
    bsize = struct.unpack_from(f, hdr, w)[0]
    plain, off = [], 0
    for cs in sizes:
        plain.append(zlib.decompress(blocks[off:off + cs]))
        off += cs
    return b"".join(plain), bsize, off


def _vtk_pack(rng, plain, bsize, w, order):
    f = order + ("Q" if w == 8 else "I")
    if rng.random() < 0.2:
        bsize = rng.choice([1, 7, 4096, 1 << 20])
    # At most 4096 blocks: a 16 MB volume in 1-byte blocks is a 285 MB
    # file that takes a minute to make and to read, and tests nothing more.
    bsize = max(bsize or 32768, len(plain) // 4096 + 1)
    parts = [plain[i:i + bsize] for i in range(0, len(plain), bsize)] or [b""]
    packed = [zlib.compress(p, 1) for p in parts]
    last = len(parts[-1]) if len(parts[-1]) != bsize else 0
    hdr = struct.pack(order + ("Q" if w == 8 else "I") * 3, len(parts), bsize, last)
    hdr += b"".join(struct.pack(f, len(p)) for p in packed)
    return hdr, b"".join(packed)


def vti_zlib(rng, data):
    """vtkZLibDataCompressor data: the first inline (base64, header and
    blocks encoded apart) array, or the appended raw block's first array."""
    if b"vtkZLibDataCompressor" not in data:
        return None
    w = 8 if b'header_type="UInt64"' in data else 4
    order = ">" if b"BigEndian" in data else "<"
    m = re.search(rb'format="binary"[^>]*>\s*([A-Za-z0-9+/=\s]+?)\s*</DataArray>', data)
    try:
        if m:
            s = re.sub(rb"\s", b"", m.group(1))
            n = struct.unpack(order + ("Q" if w == 8 else "I"), base64.b64decode(s[:(3 * w + 2) // 3 * 4])[:w])[0]
            hc = ((3 + n) * w + 2) // 3 * 4
            plain, bsize, _ = _vtk_blocks(base64.b64decode(s[:hc]), base64.b64decode(s[hc:]), w, order)
            hdr, blk = _vtk_pack(rng, plain_mutation(rng, plain), bsize, w, order)
            enc = base64.b64encode(hdr) + base64.b64encode(blk)
            return "payload-vti-base64", data[:m.start(1)] + enc + data[m.end(1):]
        a = data.find(b'encoding="raw"')
        u = data.find(b"_", a) if a >= 0 else -1
        if u < 0:
            return None
        s = u + 1
        n = struct.unpack_from(order + ("Q" if w == 8 else "I"), data, s)[0]
        hn = (3 + n) * w
        plain, bsize, used = _vtk_blocks(data[s:s + hn], data[s + hn:], w, order)
        hdr, blk = _vtk_pack(rng, plain_mutation(rng, plain), bsize, w, order)
        # Other arrays' offsets now point elsewhere: also a malformed file.
        return "payload-vti-appended", data[:s] + hdr + blk + data[s + hn + used:]
    except (zlib.error, struct.error, ValueError, IndexError):
        return None


# ---------------------------------------------------------------- DICOM

DICOM_US = [(0x0028, 0x0010), (0x0028, 0x0011), (0x0028, 0x0100), (0x0028, 0x0101), (0x0028, 0x0103),
            (0x0028, 0x0002)]
DICOM_DS = [(0x0028, 0x0030), (0x0020, 0x0032), (0x0020, 0x0037), (0x0028, 0x1053), (0x0028, 0x1052),
            (0x0018, 0x0050)]


def dicom_field(rng, data):
    """Explicit VR little endian: an image-geometry element (Rows, Columns,
    Bits, Pixel Spacing, Position, Orientation, Slope) set to an edge value,
    keeping its length."""
    g, e = rng.choice(DICOM_US + DICOM_DS)
    tag = struct.pack("<HH", g, e)
    i = data.find(tag)
    if i < 0 or i + 8 > len(data):
        return None
    vr, ln = data[i + 4:i + 6], struct.unpack_from("<H", data, i + 6)[0]
    b = bytearray(data)
    if vr == b"US" and ln == 2:
        struct.pack_into("<H", b, i + 8, rng.choice([0, 1, 7, 9, 17, 32, 33, 64, 65535, 32768]))
    elif vr in (b"DS", b"IS"):
        v = "\\".join(rng.choice(SPECIAL) for _ in range(rng.choice([1, 2, 3, 6]))).encode()
        if rng.random() < 0.7:
            v = (v + b" " * ln)[:ln]          # same length: the file stays well formed
            b[i + 8:i + 8 + ln] = v
        else:
            v += b" " * (len(v) & 1)
            b[i + 6:i + 8 + ln] = struct.pack("<H", len(v)) + v
    else:
        return None
    return "dicom-field", bytes(b)
