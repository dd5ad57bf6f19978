#!/usr/bin/env python3
"""campaign.py UMBRA DATA [--seconds N] [--seed S] [--found DIR] -- a
mutation campaign over the real volumes in DATA (../shared/data): mutants
of every format's files (mutators.py), each through `umbra info` and
`umbra render` (UMBRA is the tool of a sanitizer build) with a per-run
timeout that counts as a hang, rendering over an output file that exists
before and must stay intact or become a complete image (outcome.py).

Deterministic for a --seed: the mutants are drawn in a fixed order, and
the time bound only decides how many of them run. Prints per-format counts
(mutants, refusals, successes, crashes, hangs, damaged outputs, and noisy:
refusals whose message is not one line) and saves every crashing, hanging
or damaging mutant under --found with a repro.sh. Exits 1 on any crash,
hang or damaged output (noisy refusals too with --strict-messages).
Mutants live in a temporary folder that is removed at the end."""
import argparse
import os
import random
import shutil
import sys
import tempfile
import time

sys.dont_write_bytecode = True      # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mutators as M  # noqa: E402
import outcome  # noqa: E402

TEXT = {".nhdr": ("nrrd", "nrrd"), ".nrrd": ("nrrd", "nrrd"), ".mhd": ("mhd", "mhd"), ".mha": ("mhd", "mhd"),
        ".vtk": ("vtk", "vtk"), ".vti": ("vti", "xml"), ".vvd": ("vvd", "xml"), ".dat": ("dat", "dat")}


def datasets(root):
    """(format, folder, input name or '' for the folder, [(file, role)])
    for each volume under root; roles say which mutations apply."""
    out = []
    for folder, _, files in sorted(os.walk(root)):
        files = sorted(files)
        if any(f.endswith(".dcm") for f in files):
            out.append(("dicom", folder, "", [(f, "dicom") for f in files if f.endswith(".dcm")]))
            continue
        heads = [f for f in files if os.path.splitext(f)[1] in TEXT]
        for h in heads:
            fmt, dialect = TEXT[os.path.splitext(h)[1]]
            parts = [(h, "text:" + dialect)]
            others = [f for f in files if f not in heads and not f.endswith((".md", ".tsv"))]
            parts += [(f, "zlib" if f.endswith(".zraw") else "data") for f in others]
            out.append((fmt, folder, h, parts))
        for f in files:
            if f.endswith((".nii.gz", ".nii")):
                out.append(("nifti", folder, f, [(f, "nifti")]))
    return out


def mutate(rng, data, role):
    """One mutant of a file's bytes for its role: (kind, bytes)."""
    if role.startswith("text:"):
        fmt = role[5:]
        ops = [M.flip, M.truncate, lambda r, d: M.header_field(r, d, fmt), lambda r, d: M.header_field(r, d, fmt),
               lambda r, d: M.header_field(r, d, fmt), lambda r, d: M.long_line(r, d, fmt)]
        if fmt in ("nrrd", "mhd"):
            ops += [lambda r, d: M.gzip_payload(r, d, fmt)] * 2
        if fmt == "xml":
            ops += [M.vti_zlib] * 3
    elif role == "zlib":
        ops = [lambda r, d: M.gzip_payload(r, d, "zlib")] * 3 + [M.truncate, M.flip]
    elif role == "nifti":
        ops = [M.nifti_gz] * 3 + [lambda r, d: M.gzip_payload(r, d, "gz")] * 2 + [M.truncate, M.flip]
    elif role == "dicom":
        ops = [M.dicom_field] * 3 + [M.truncate, M.flip]
    else:                                   # a headerless data file
        ops = [M.truncate, M.flip]
    for _ in range(8):
        got = rng.choice(ops)(rng, data)
        if got:
            return got
    return M.flip(rng, data) or ("empty", b"")


def build_mutant(work, folder, target, kind_bytes):
    """work/ gets every file of folder as a symlink, except target, written
    with the mutant's bytes."""
    if os.path.isdir(work):
        shutil.rmtree(work)
    os.makedirs(work)
    for f in os.listdir(folder):
        if f != target:
            os.symlink(os.path.join(folder, f), os.path.join(work, f))
    with open(os.path.join(work, target), "wb") as f:
        f.write(kind_bytes)


def save(found, n, fmt, verdict, folder, inp, target, data, cmds, err, data_root):
    d = os.path.join(found, "%s-%s-%03d" % (fmt, verdict, n))
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, target), "wb") as f:
        f.write(data)
    rel = os.path.relpath(folder, data_root)
    with open(os.path.join(d, "repro.sh"), "w") as f:
        f.write("#!/bin/sh\n# repro.sh UMBRA DATA: the dataset %s with %s replaced by this folder's copy.\n"
                "set -u\nhere=$(cd \"$(dirname \"$0\")\" && pwd)\nw=$(mktemp -d)\n"
                "for x in \"$2/%s\"/*; do ln -s \"$x\" \"$w/\"; done\nrm -f \"$w/%s\"; cp \"$here/%s\" \"$w/\"\n"
                % (rel, target, rel, target, target))
        for c in cmds:
            f.write("\"$1\" %s\n" % " ".join(a if a != "@IN" else "\"$w/%s\"" % inp for a in c))
        f.write("rm -rf \"$w\"\n")
    with open(os.path.join(d, "stderr.txt"), "w") as f:
        f.write(err)
    return d


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("umbra")
    ap.add_argument("data")
    ap.add_argument("--seconds", type=float, default=180)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=60, help="seconds a run may take before it is a hang")
    ap.add_argument("--size", default="32x32")
    ap.add_argument("--found", default="campaign-found", help="where failing mutants are saved")
    ap.add_argument("--formats", default="", help="comma-separated formats to mutate (default all)")
    ap.add_argument("--strict-messages", action="store_true", help="a refusal of more or less than one line fails")
    a = ap.parse_args()
    umbra = os.path.abspath(a.umbra)
    root = os.path.abspath(a.data)
    sets = datasets(root)
    if a.formats:
        sets = [s for s in sets if s[0] in a.formats.split(",")]
    if not sets:
        sys.exit("campaign: no volumes under %s" % root)
    size = tuple(int(v) for v in a.size.split("x"))
    here = os.path.dirname(os.path.abspath(__file__))
    env = dict(os.environ)
    env.setdefault("ASAN_OPTIONS", "halt_on_error=1:detect_leaks=1:allocator_may_return_null=1:max_allocation_size_mb=2048")
    env.setdefault("UBSAN_OPTIONS", "halt_on_error=1:print_stacktrace=1")
    env.setdefault("LSAN_OPTIONS", "suppressions=%s:print_suppressions=0"
                   % os.path.join(os.path.dirname(os.path.dirname(here)), "fuzz", "lsan.supp"))
    rng = random.Random(a.seed)
    counts = {}
    keys = ("mutants", "refusals", "successes", "crashes", "hangs", "damaged", "noisy")
    bad = 0
    tmp = tempfile.mkdtemp(prefix="umbra-campaign-", dir="/dev/shm" if os.path.isdir("/dev/shm") else None)
    cache = {}
    deadline = time.monotonic() + a.seconds
    n = 0
    try:
        while time.monotonic() < deadline:
            fmt, folder, inp, parts = sets[n % len(sets)]
            n += 1
            # The header most of the time: it decides how the rest is read.
            target, role = parts[0] if rng.random() < 0.75 or len(parts) == 1 else rng.choice(parts[1:])
            src = os.path.join(folder, target)
            if src not in cache:
                with open(src, "rb") as f:
                    cache[src] = f.read()
            kind, data = mutate(rng, cache[src], role)
            work = os.path.join(tmp, "m")
            build_mutant(work, folder, target, data)
            out = os.path.join(tmp, "out.png")
            before = outcome.tiny_png()
            with open(out, "wb") as f:
                f.write(before)
            path = os.path.join(work, inp) if inp else work
            cmds = [["info", "@IN"], ["render", "@IN", "-o", out, "--size", a.size, "--threads", "1"]]
            verdicts, errs = [], []
            for c in cmds:
                code, err = outcome.run([umbra] + [path if x == "@IN" else x for x in c], a.timeout, env)
                v = outcome.classify(code, err)
                if c[0] == "render" and v not in ("crash", "hang"):
                    p = outcome.output_problem(before, out, code, size)
                    if p:
                        v, err = "damaged", err + "\ncampaign: " + p + "\n"
                verdicts.append(v)
                errs.append("$ umbra %s\n%s(exit %s)\n" % (" ".join(path if x == "@IN" else x for x in c), err, code))
            c = counts.setdefault(fmt, dict.fromkeys(keys, 0))
            c["mutants"] += 1
            order = ["crash", "hang", "damaged", "noisy", "refusal", "success"]
            worst = min(verdicts, key=order.index)
            c[{"crash": "crashes", "hang": "hangs", "damaged": "damaged", "noisy": "noisy",
               "refusal": "refusals", "success": "successes"}[worst]] += 1
            failing = worst in ("crash", "hang", "damaged") or (worst == "noisy" and a.strict_messages)
            # Noisy refusals are kept too (a few per format), for their messages.
            if failing or (worst == "noisy" and c["noisy"] <= 5):
                d = save(os.path.abspath(a.found), n, fmt, worst, folder, inp or ".", target, data,
                         [[x.replace(out, "out.png") for x in cm] for cm in cmds], "".join(errs), root)
                if failing:
                    bad += 1
                    print("campaign: %s %s (%s of %s): %s" % (fmt, worst, kind, target, d), file=sys.stderr)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print("campaign: seed %d, %.0f s, %d mutants" % (a.seed, a.seconds, n))
    print("%-8s %s" % ("format", " ".join("%9s" % k for k in keys)))
    total = dict.fromkeys(keys, 0)
    for fmt in sorted(counts):
        print("%-8s %s" % (fmt, " ".join("%9d" % counts[fmt][k] for k in keys)))
        for k in keys:
            total[k] += counts[fmt][k]
    print("%-8s %s" % ("total", " ".join("%9d" % total[k] for k in keys)))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
