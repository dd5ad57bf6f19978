#!/usr/bin/env python3
"""compare_pfm.py REF.pfm OUT.pfm [REF_WHITE.pfm OUT_WHITE.pfm] [--max-rmse R]

Relative RMSE of OUT against REF (rms of the difference over rms of REF,
every channel of every pixel) at most R (default 1e-4). With the two
renders on a white background too, the coverage must be identical: a
pixel is covered (alpha > 0) when its black-background colour is not 0 or
its white-background colour is not 1 (alpha = 0 leaves exactly the
background). Prints the numbers; exits 1 on a failure."""
import array
import math
import sys


def read_pfm(path):
    with open(path, "rb") as f:
        data = f.read()
    parts = data.split(b"\n", 3)
    if parts[0] != b"PF":
        sys.exit(f"{path}: not an RGB PFM")
    w, h = (int(v) for v in parts[1].split())
    scale = float(parts[2])
    px = array.array("f")
    px.frombytes(parts[3][: w * h * 3 * 4])
    if (scale < 0) != (sys.byteorder == "little"):
        px.byteswap()
    return w, h, px


def main():
    args = [a for a in sys.argv[1:]]
    limit = 1e-4
    if "--max-rmse" in args:
        i = args.index("--max-rmse")
        limit = float(args[i + 1])
        del args[i:i + 2]
    if len(args) not in (2, 4):
        sys.exit(__doc__)
    w, h, ref = read_pfm(args[0])
    w2, h2, out = read_pfm(args[1])
    if (w, h) != (w2, h2):
        print(f"FAIL: sizes differ, {w}x{h} and {w2}x{h2}")
        return 1
    num = sum((a - b) ** 2 for a, b in zip(ref, out))
    den = sum(a * a for a in ref)
    rel = math.sqrt(num / den) if den > 0 else math.sqrt(num)
    ok = rel <= limit
    print(f"relative RMSE {rel:.3g} (limit {limit:g})")
    if len(args) == 4:
        _, _, refw = read_pfm(args[2])
        _, _, outw = read_pfm(args[3])

        def coverage(black, white):
            return [any(black[3 * i + c] != 0.0 or white[3 * i + c] != 1.0 for c in range(3)) for i in range(w * h)]

        cr, co = coverage(ref, refw), coverage(out, outw)
        differ = sum(a != b for a, b in zip(cr, co))
        print(f"covered pixels {sum(cr)} and {sum(co)}, {differ} differ")
        ok = ok and differ == 0 and sum(cr) > 0
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
