#!/usr/bin/env python3
"""Check that every #include points down the layers of layers.json.

Each library of layers.json owns a folder (its sub-folders too, unless another library owns
them); a file may include headers of its own library and of the libraries reachable down the
'uses' arrows, nothing else. Files of the 'free' folders (tests, benchmarks) may include
anything. A C++ source in no library's folder and no free folder is an error too (it would be
built by nobody, or by a flat pile).

  scripts/check_layers.py [--root DIR] [--stamp FILE]

Prints one line per violation (file:line, the header, both libraries, what is allowed) and
exits 1 if there is any; --stamp FILE is touched on success (the build's check_layers target).
"""
import argparse
import json
import os
import re
import sys

SOURCE_EXT = (".h", ".hpp", ".cpp", ".cc", ".inl")
INCLUDE = re.compile(r'^\s*#\s*include\s*"([^"]+)"')
SKIP_DIRS = {".git", "build", "out", ".cache", "__pycache__"}


def load_layers(root):
    with open(os.path.join(root, "layers.json")) as f:
        layers = json.load(f)
    libs = {l["name"]: l for l in layers["libraries"]}
    for l in libs.values():
        for u in l["uses"]:
            if u not in libs:
                raise SystemExit(f"layers.json: {l['name']} uses unknown library {u}")
    return libs, layers.get("free", [])


def closure(libs, name):
    seen, todo = set(), [name]
    while todo:
        n = todo.pop()
        if n in seen:
            continue
        seen.add(n)
        todo.extend(libs[n]["uses"])
    return seen


def owner(path, libs, free):
    """The library owning a tree-relative path (longest folder prefix), 'free', or None."""
    best, best_len = None, -1
    for l in libs.values():
        folder = l["folder"].rstrip("/") + "/"
        if path.startswith(folder) and len(folder) > best_len:
            best, best_len = l["name"], len(folder)
    for f in free:
        folder = f.rstrip("/") + "/"
        if path.startswith(folder) and len(folder) > best_len:
            best, best_len = "free", len(folder)
    return best


def sources(root):
    for d, dirs, files in os.walk(root):
        dirs[:] = sorted(x for x in dirs if x not in SKIP_DIRS and not x.startswith("."))
        for f in sorted(files):
            if f.endswith(SOURCE_EXT):
                yield os.path.relpath(os.path.join(d, f), root).replace(os.sep, "/")


def check(root):
    libs, free = load_layers(root)
    allowed = {n: closure(libs, n) for n in libs}
    problems = []
    for path in sources(root):
        own = owner(path, libs, free)
        if own is None:
            problems.append(f"{path}: in no library's folder (layers.json) and no free folder")
            continue
        if own == "free":
            continue
        with open(os.path.join(root, path), errors="replace") as f:
            lines = f.readlines()
        for lineno, line in enumerate(lines, 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            inc = m.group(1)
            # Resolve as the compiler does: beside the file first, then from the source root.
            beside = os.path.normpath(os.path.join(os.path.dirname(path), inc)).replace(os.sep, "/")
            if os.path.exists(os.path.join(root, beside)):
                target = beside
            elif os.path.exists(os.path.join(root, inc)):
                target = os.path.normpath(inc).replace(os.sep, "/")
            else:
                continue  # not a header of this tree
            tgt = owner(target, libs, free)
            if tgt in allowed[own]:
                continue
            ok = sorted(libs[n]["folder"] for n in allowed[own])
            what = "a test or benchmark file" if tgt == "free" else (
                f"{tgt} ({libs[tgt]['folder']}/)" if tgt else "no library")
            problems.append(
                f"{path}:{lineno}: includes {target}, of {what}; {own} ({libs[own]['folder']}/) "
                f"may include only {', '.join(ok)} (layers.json)")
    return problems


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--root", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    ap.add_argument("--stamp", help="touch this file when the tree passes")
    a = ap.parse_args()
    root = os.path.abspath(a.root)
    problems = check(root)
    for p in problems:
        print(p)
    if problems:
        print(f"check_layers: {len(problems)} include(s) against the layers of layers.json",
              file=sys.stderr)
        return 1
    if a.stamp:
        with open(a.stamp, "w") as f:
            f.write("ok\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
