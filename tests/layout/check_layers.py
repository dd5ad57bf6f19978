#!/usr/bin/env python3
"""check_layers.py SOURCE_DIR -- fail when an #include in src/ or tools/
goes upward across the layers of docs/ARCHITECTURE.md, or when files or
folders include each other in a circle.

A file's layer is that of the longest folder prefix in LAYERS. A file may
include files of its own folder, of lower layers, and the public header;
folders of the same rank (the three renderers, the two programs) may not
include each other."""
import os
import re
import sys

# (folder, rank): lower ranks are lower layers.
LAYERS = [
    ("include", 0),
    ("src/base", 1),
    ("src/data", 2),
    ("src/tf", 3),
    ("src/io", 4),
    ("src/render/core", 5),
    ("src/render/skip", 6),
    ("src/render/frame", 7),
    ("src/render/simd", 8),
    ("src/render/ray", 9),
    ("src/render/lightvol", 9),
    ("src/render/slice", 9),
    ("src/render", 10),
    ("tools/cli", 11),
    ("tools/umbra", 12),
    ("tools/viewer", 12),
    ("tools/mpi", 12),
]
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)


def folder_of(path):
    best = None
    for folder, rank in LAYERS:
        if path == folder or path.startswith(folder + "/"):
            if best is None or len(folder) > len(best[0]):
                best = (folder, rank)
    return best


def resolve(root, including, name):
    """The repository path an include names: beside the including file,
    then from src/, include/ and tools/ (the build's include paths)."""
    here = os.path.dirname(including)
    for base in (here, "src", "include", "tools"):
        p = os.path.normpath(os.path.join(base, name))
        if os.path.isfile(os.path.join(root, p)):
            return p
    return None


def find_cycle(graph):
    """A list of nodes forming a cycle in graph (dict node -> set), or None."""
    state, stack = {}, []

    def visit(n):
        state[n] = 1
        stack.append(n)
        for m in sorted(graph.get(n, ())):
            if state.get(m) == 1:
                return stack[stack.index(m):] + [m]
            if m not in state:
                c = visit(m)
                if c:
                    return c
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(graph):
        if n not in state:
            c = visit(n)
            if c:
                return c
    return None


def main():
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else ".")
    errors, files, folders = [], {}, {}
    for top in ("src", "tools", "include"):
        for dp, _, names in os.walk(os.path.join(root, top)):
            for n in names:
                if not n.endswith((".c", ".h", ".cpp")):
                    continue
                path = os.path.relpath(os.path.join(dp, n), root)
                here = folder_of(path)
                if here is None:
                    errors.append(f"{path}: in no layer (add its folder to tests/layout/check_layers.py)")
                    continue
                text = open(os.path.join(root, path), encoding="utf-8", errors="replace").read()
                for name in INCLUDE.findall(text):
                    target = resolve(root, path, name)
                    if target is None:
                        continue          # a system or generated header
                    there = folder_of(target)
                    if there is None:
                        errors.append(f"{path}: includes {target}, which is in no layer")
                        continue
                    files.setdefault(path, set()).add(target)
                    if there[0] != here[0]:
                        folders.setdefault(here[0], set()).add(there[0])
                        if there[1] >= here[1]:
                            errors.append(f"{path} ({here[0]}) includes {target} ({there[0]}): "
                                          f"not a lower layer")
    for graph, what in ((files, "files"), (folders, "folders")):
        cycle = find_cycle(graph)
        if cycle:
            errors.append(f"the {what} include each other in a circle: " + " -> ".join(cycle))
    for e in errors:
        print("check_layers: " + e)
    nfiles = len({p for p in files} | {t for s in files.values() for t in s})
    print(f"check_layers: {nfiles} files, {len(folders)} folders with includes across folders, "
          f"{len(errors)} problems")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
