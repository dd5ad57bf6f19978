"""make_gz_case.py -- gzip-encoded NRRDs for umbra-mpi's streamed brick reads.

  make_gz_case.py copy RAW.nrrd DIR NAME
      DIR/NAME.nrrd (attached, encoding gzip) and DIR/NAME.nhdr with
      DIR/NAME.raw.gz (detached) holding the voxels of the raw-encoded
      RAW.nrrd (make_raw_case.sh), its header otherwise unchanged.
  make_gz_case.py synthetic N DIR NAME
      DIR/NAME.nrrd: N^3 uint16 (a ball of rising values in a dimmer
      shell), gzip, written slab by slab (never the whole in memory).
"""
import gzip
import os
import sys


def copy(raw, out_dir, name):
    with open(raw, "rb") as f:
        data = f.read()
    end = data.index(b"\n\n") + 2
    head = data[:end].decode()
    lines = [l for l in head.splitlines() if l and not l.startswith("encoding:")]
    gz = gzip.compress(data[end:], compresslevel=6)
    with open(os.path.join(out_dir, name + ".nrrd"), "wb") as f:
        f.write(("\n".join(lines + ["encoding: gzip"]) + "\n\n").encode())
        f.write(gz)
    with open(os.path.join(out_dir, name + ".raw.gz"), "wb") as f:
        f.write(gz)
    with open(os.path.join(out_dir, name + ".nhdr"), "w") as f:
        f.write("\n".join(lines + ["encoding: gzip", "data file: %s.raw.gz" % name]) + "\n")


def synthetic(n, out_dir, name):
    c = (n - 1) / 2.0
    with open(os.path.join(out_dir, name + ".nrrd"), "wb") as f:
        f.write(("NRRD0004\ntype: ushort\ndimension: 3\nsizes: %d %d %d\nencoding: gzip\nendian: little\n\n"
                 % (n, n, n)).encode())
        with gzip.GzipFile(fileobj=f, mode="wb", compresslevel=1) as g:
            for z in range(n):
                rows = []
                for y in range(n):
                    d2 = (y - c) ** 2 + (z - c) ** 2
                    row = bytearray(2 * n)
                    for x in range(0, n, 8):      # 8-voxel runs: quick to write, still a shape
                        r2 = (d2 + (x - c) ** 2) / (c * c)
                        v = 0 if r2 > 1 else (20000 if r2 > 0.8 else int(40000 * (1 - r2)))
                        run = v.to_bytes(2, "little") * min(8, n - x)
                        row[2 * x:2 * x + len(run)] = run
                    rows.append(bytes(row))
                g.write(b"".join(rows))


if __name__ == "__main__":
    what, arg, out_dir, name = sys.argv[1:5]
    os.makedirs(out_dir, exist_ok=True)
    if what == "copy":
        copy(arg, out_dir, name)
    else:
        synthetic(int(arg), out_dir, name)
