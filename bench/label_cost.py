#!/usr/bin/env python3
"""label_cost.py -- what --labels costs a frame: the abdominal CT of
../shared/data (TotalSegmentator's example, 122x101x30) with CT-bone,
alone and with its segmentation overlaid, 512x512, per shadow method.

A frame is what an interactive session pays for each new view: the
renderers are warmed first (the label map's cells and the macrocells are
built once per volume), and the view turns a little every round, so the
light, 45 degrees above the view, moves with it and the light grid is
rebuilt every frame; the rows render in turn, so that they share the
machine's load. Reported per row: the median over ROUNDS of the frame's
time (the render's ms_total: set-up, light pass, ray casting) and the
median of its ratios to the CT alone in the same round;
with --scalar, the same with the scalar code beside.

  python3 bench/label_cost.py [--build DIR] [--rounds N] [--threads T] [--scalar]
"""
import argparse
import os
import statistics
import sys

here = os.path.dirname(os.path.abspath(__file__))
ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
ap.add_argument("--build", default=os.path.join(here, "..", "build"), help="the CMake build folder (default build/)")
ap.add_argument("--rounds", type=int, default=9, help="frames per row (default 9)")
ap.add_argument("--threads", type=int, default=2, help="render threads (default 2)")
ap.add_argument("--scalar", action="store_true", help="also the scalar code's rows")
args = ap.parse_args()
sys.path.insert(0, os.path.join(args.build, "python"))
import umbra  # noqa: E402

data = os.environ.get("UMBRA_SHARED_DATA", os.path.join(here, "..", "..", "shared", "data"))
ct = umbra.load(os.path.join(data, "totalseg_example", "example_ct_sm.nii.gz"))
seg = umbra.load(os.path.join(data, "totalseg_example", "example_seg.nii.gz"))
table = os.path.join(data, "totalseg_example", "example_seg.nii.gz")


def renderer(shadows, labels, simd):
    """A warmed renderer of the row and its options."""
    r = umbra.Renderer()
    opts = dict(tf="ct-bone", shadows=shadows, threads=args.threads, size=(512, 512))
    if simd:
        opts["simd"] = simd
    if labels:
        opts.update(labels=seg, label_table=table)
    r.render(ct, view=(90, 30), **opts)                   # the per-volume caches
    return r, opts


print("%-12s %-15s %9s %7s" % ("shadows", "case", "frame_ms", "ratio"))
for shadows in ("none", "raymarch", "lightvolume", "halfangle"):
    rows = [("ct", False, None), ("overlay", True, None)]
    if args.scalar:
        rows += [("ct-scalar", False, "scalar"), ("overlay-scalar", True, "scalar")]
    rend = [renderer(shadows, labels, simd) for _, labels, simd in rows]
    t = [[] for _ in rows]                                # per row: ms_total a round
    for i in range(args.rounds):
        view = ((i % 5 - 2) * 4, 0)                       # around anterior: the light moves
        for k, (r, opts) in enumerate(rend):              # the rows in turn, so that they share the load
            t[k].append(r.render(ct, view=view, **opts).stats["ms_total"])
    for (name, _, _), f in zip(rows, t):
        print("%-12s %-15s %9.2f %7.2f" % (shadows, name, statistics.median(f),
                                           statistics.median(a / b for a, b in zip(f, t[0]))))
