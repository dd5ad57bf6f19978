"""outcome.py -- what campaign.py makes of one run of the tool: a crash
(a signal, an abort's or segfault's exit code, or a sanitizer's report), a
hang (the timeout), a refusal (non-zero exit with its one-line message), a
success; and whether the output file that existed before the run is still
intact or has become a complete, valid PNG (never half an image)."""
import os
import signal
import struct
import subprocess
import zlib

SANITIZER_MARKS = ("AddressSanitizer", "LeakSanitizer", "UndefinedBehaviorSanitizer", "runtime error:",
                   "ThreadSanitizer", "MemorySanitizer", "SUMMARY: ", "Assertion `", "terminate called",
                   "Segmentation fault", "stack smashing")
# 128 + SIGILL, SIGTRAP, SIGABRT, SIGBUS, SIGFPE, SIGSEGV: a shell's report
# of a signal, or a child that re-raised one.
SIGNAL_CODES = {128 + s for s in (4, 5, 6, 7, 8, 11)}


def run(argv, timeout, env):
    """(returncode or None on timeout, stderr text). The run gets its own
    process group, killed whole on a timeout (threads, GDCM's child)."""
    p = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                         env=env, start_new_session=True)
    try:
        _, err = p.communicate(timeout=timeout)
        return p.returncode, err.decode("utf-8", "replace")
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        _, err = p.communicate()
        return None, err.decode("utf-8", "replace")


def classify(code, err):
    """'hang', 'crash', 'success', 'refusal', or 'noisy' (a refusal whose
    message is not one line: none, or several)."""
    if code is None:
        return "hang"
    # The tool's own lines ("umbra render: ...") may quote a contained
    # failure (GDCM's child asserting); a report is anything else.
    foreign = "\n".join(ln for ln in err.splitlines() if not ln.startswith("umbra"))
    if code < 0 or code in SIGNAL_CODES or any(m in foreign for m in SANITIZER_MARKS):
        return "crash"
    if code == 0:
        return "success"
    # Warnings ("umbra: warning: ...") may precede the one sentence.
    lines = [ln for ln in err.splitlines() if ln.strip() and ": warning: " not in ln]
    return "refusal" if len(lines) == 1 else "noisy"


def tiny_png():
    """A valid 1x1 grey PNG: the output that exists before each render."""
    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 1, 1, 8, 0, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(b"\x00\x80")) + chunk(b"IEND", b""))


def png_problem(data, size=None):
    """None if data is a complete PNG (signature, every chunk's CRC, IHDR
    first, IEND last with nothing after it, IDAT inflating to exactly the
    rows IHDR promises); else what is wrong with it."""
    if not data.startswith(b"\x89PNG\r\n\x1a\n"):
        return "no PNG signature"
    i, ihdr, idat, end = 8, None, b"", False
    while i < len(data):
        if i + 12 > len(data):
            return "truncated chunk at %d" % i
        n, t = struct.unpack(">I4s", data[i:i + 8])
        body = data[i + 8:i + 8 + n]
        if len(body) != n or i + 12 + n > len(data):
            return "truncated %r chunk" % t
        if struct.unpack(">I", data[i + 8 + n:i + 12 + n])[0] != zlib.crc32(t + body) & 0xffffffff:
            return "bad CRC in %r" % t
        if ihdr is None and t != b"IHDR":
            return "first chunk is %r" % t
        if t == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif t == b"IDAT":
            idat += body
        elif t == b"IEND":
            end = True
            i += 12 + n
            break
        i += 12 + n
    if not end:
        return "no IEND"
    if i != len(data):
        return "%d bytes after IEND" % (len(data) - i)
    w, h, depth, ctype = ihdr[:4]
    if size and (w, h) != size:
        return "image is %dx%d, asked for %dx%d" % (w, h, size[0], size[1])
    channels = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}.get(ctype)
    if channels is None or ihdr[6]:
        return "colour type %d / interlace %d" % (ctype, ihdr[6])
    try:
        raw = zlib.decompress(idat)
    except zlib.error as e:
        return "IDAT does not inflate: %s" % e
    want = h * (1 + (w * channels * depth + 7) // 8)
    if len(raw) != want:
        return "IDAT holds %d bytes, %d expected" % (len(raw), want)
    return None


def output_problem(before, path, code, size):
    """After a render: a success must leave a complete image of the size
    asked for; a failure must leave the old file as it was (or, at worst, a
    complete new image)."""
    try:
        with open(path, "rb") as f:
            after = f.read()
    except OSError:
        return "output file gone"
    if code == 0:
        return png_problem(after, size)
    if after == before:
        return None
    p = png_problem(after)
    return None if p is None else "failed run changed the output: " + p
