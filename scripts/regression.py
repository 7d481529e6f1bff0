#!/usr/bin/env python3
"""The regression corpus: record runs of rtsim and prove later ones identical.

A change that must not change behaviour (a move, a de-duplication, a simulation speed-up) is
proven by recorded runs: every figure of stats.json except wall-clock times, and every image,
must stay the same. The runs are listed in tests/regression/corpus.txt; a recording is one JSON
file per run (the normalised stats.json, the exit status and the SHA-256 of every image).

  scripts/regression.py record DIR [--rtsim BIN]   run the corpus, write DIR/<run>.json
  scripts/regression.py check DIR [--rtsim BIN]    run the corpus, compare with DIR; exit 1 on
                                                   any difference
  scripts/regression.py compare A B                compare two recordings (exit 1 if a figure
                                                   changed or vanished; --allow-added tolerates
                                                   keys that B adds)

Wall-clock figures (golden and simulator times, rates per host second, the model's own wall
time and its thread count) are dropped before comparing; file paths are written relative to the source tree, the
shared scenes and the run's folder, so recordings of two checkouts compare equal.
"""
import argparse
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

SOURCE = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
CORPUS = os.path.join(SOURCE, "tests", "regression", "corpus.txt")

# Figures that measure the host, not the model: dropped before comparing. Each entry is a path
# of keys; "*" drops the whole section.
WALL_CLOCK = [
    ("golden", "wall_seconds"), ("golden", "rays_per_second"), ("golden", "fps"),
    ("simulator", "*"),
    ("fidelity", "wall_seconds"), ("fidelity", "hit_check_seconds"),
    ("fidelity", "calibration_seconds"), ("fidelity", "phase_one", "seconds"),
    ("sampling", "calibration", "seconds"),
    ("fidelity", "model_threads"),  # the host's cores by default; the results are the same
    ("kdtree", "build_seconds"),
    ("kdtree", "cache"),  # the host's cache state (hit, miss or off), not the model
    ("two_level", "build_seconds"), ("two_level", "top_build_seconds"),
    ("two_level", "top_level", "build_seconds"),
]
# Sections that only time the host and that recordings made before them lack: removed.
HOST_ONLY = ("timing",)
IMAGES = ("chip.png", "chip.exr", "golden.png", "golden.exr", "diff.png")
# Trace files a run writes into its folder (by suffix): hashed like the images.
TRACE_SUFFIXES = (".vcd", ".rtmem", ".rtrays")


def read_corpus(path=CORPUS):
    runs = []
    with open(path) as f:
        for lineno, line in enumerate(f, 1):
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            if "|" not in line:
                sys.exit(f"{path}:{lineno}: expected 'NAME | rtsim arguments'")
            name, args = (s.strip() for s in line.split("|", 1))
            runs.append((name, args))
    return runs


def drop_wall_clock(j):
    for key in HOST_ONLY:
        j.pop(key, None)
    for path in WALL_CLOCK:
        node = j
        for key in path[:-1]:
            node = node.get(key) if isinstance(node, dict) else None
            if node is None:
                break
        if not isinstance(node, dict):
            continue
        if path[-1] == "*":
            if path[0] in j and j[path[0]] is not None:
                j[path[0]] = "<wall clock>"
        else:
            node.pop(path[-1], None)
    return j


# SystemC wraps an exception that leaves a process ("Error: (E549) uncaught exception: TEXT
# In file: ... In process: NAME @ TIME"); the activity-driven scheduler reports TEXT alone. The
# exception's own text is what is compared.
SC_WRAPPER = re.compile(r"^Error: \(E549\) uncaught exception: (.*?)\nIn file: .*$", re.S)


def unwrap_errors(j):
    out = j.get("outcome") if isinstance(j, dict) else None
    if isinstance(out, dict) and isinstance(out.get("error"), str):
        out["error"] = SC_WRAPPER.sub(r"\1", out["error"])
    return j


def relative_paths(value, roots):
    """Strings naming files under one of `roots` (name -> path) are written relative to it."""
    if isinstance(value, dict):
        return {k: relative_paths(v, roots) for k, v in value.items()}
    if isinstance(value, list):
        return [relative_paths(v, roots) for v in value]
    if isinstance(value, str):
        for name, root in roots:
            if root and root in value:
                value = value.replace(root, "{" + name + "}")
    return value


# OpenEXR files carry the time they were written (attribute capDate, "YYYY:MM:DD hh:mm:ss");
# it is blanked before hashing so that the hash is the pixels' and the other attributes'.
CAPDATE = re.compile(rb"(capDate\x00string\x00.{4})\d{4}:\d\d:\d\d \d\d:\d\d:\d\d", re.S)
# A VCD's header names the day it was written ($date ... $end): blanked the same way.
VCD_DATE = re.compile(rb"\$date.*?\$end", re.S)


def sha256(path):
    with open(path, "rb") as f:
        data = f.read()
    if path.endswith(".exr"):
        data = CAPDATE.sub(lambda m: m.group(1) + b"0000:00:00 00:00:00", data, count=1)
    if path.endswith(".vcd"):
        data = VCD_DATE.sub(b"$date $end", data, count=1)
    return hashlib.sha256(data).hexdigest()


def run_corpus(rtsim, shared, runs_dir, only=None, progress=True):
    """Run every corpus entry into runs_dir/<name>; returns {name: record}."""
    records = {}
    runs = [r for r in read_corpus() if not only or r[0] in only]
    env = dict(os.environ, SYSTEMC_DISABLE_COPYRIGHT_MESSAGE="1")
    for i, (name, args) in enumerate(runs, 1):
        out = os.path.join(runs_dir, name)
        os.makedirs(out, exist_ok=True)
        argv = [rtsim] + args.format(shared=shared, out=out, runs=runs_dir).split()
        argv += ["--out", out]
        if progress:
            print(f"[{i}/{len(runs)}] {name}", file=sys.stderr, flush=True)
        p = subprocess.run(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True)
        roots = [("run", out), ("runs", runs_dir), ("shared", shared), ("source", SOURCE)]
        stats_path = os.path.join(out, "stats.json")
        stats = None
        if os.path.exists(stats_path):
            with open(stats_path) as f:
                stats = relative_paths(unwrap_errors(drop_wall_clock(json.load(f))), roots)
        images = {n: sha256(os.path.join(out, n)) for n in IMAGES
                  if os.path.exists(os.path.join(out, n))}
        images.update({n: sha256(os.path.join(out, n)) for n in sorted(os.listdir(out))
                       if n.endswith(TRACE_SUFFIXES)})
        records[name] = {"args": args, "exit_status": p.returncode, "stats": stats,
                         "images": images}
        if stats is None:
            records[name]["stderr"] = relative_paths(p.stderr[-2000:], roots)
    return records


def differences(a, b, path=""):
    """(changed, removed, added) key paths between two JSON values."""
    changed, removed, added = [], [], []
    if isinstance(a, dict) and isinstance(b, dict):
        for k in a:
            p = f"{path}.{k}" if path else k
            if k not in b:
                removed.append(p)
            else:
                c, r, d = differences(a[k], b[k], p)
                changed += c
                removed += r
                added += d
        added += [f"{path}.{k}" if path else k for k in b if k not in a]
    elif isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b)):
            c, r, d = differences(x, y, f"{path}[{i}]")
            changed += c
            removed += r
            added += d
    elif a != b:
        changed.append(f"{path}: {json.dumps(a)[:80]} -> {json.dumps(b)[:80]}")
    return changed, removed, added


def compare(old, new, allow_added=False):
    """Print every difference between two sets of records; True when they are identical."""
    ok = True
    for name in old:
        if name not in new:
            print(f"{name}: missing from the new recording")
            ok = False
            continue
        changed, removed, added = differences(old[name], new[name])
        for c in changed:
            print(f"{name}: changed {c}")
        for r in removed:
            print(f"{name}: removed {r}")
        for a in added:
            print(f"{name}: added {a}")
        if changed or removed or (added and not allow_added):
            ok = False
    for name in new:
        if name not in old:
            print(f"{name}: not in the old recording")
    return ok


def load_records(d):
    records = {}
    for f in sorted(os.listdir(d)):
        if f.endswith(".json"):
            with open(os.path.join(d, f)) as fh:
                records[f[:-5]] = json.load(fh)
    return records


def save_records(d, records):
    os.makedirs(d, exist_ok=True)
    for name, r in records.items():
        tmp = os.path.join(d, name + ".json.tmp")
        with open(tmp, "w") as f:
            json.dump(r, f, indent=1, sort_keys=True)
            f.write("\n")
        os.replace(tmp, os.path.join(d, name + ".json"))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    for c in ("record", "check"):
        s = sub.add_parser(c)
        s.add_argument("dir", help="folder of recorded runs (<run>.json)")
        s.add_argument("--rtsim", default=os.path.join(SOURCE, "build", "default", "rtsim"))
        s.add_argument("--shared", default=os.path.normpath(os.path.join(SOURCE, "..", "shared",
                                                                         "scenes")))
        s.add_argument("--only", nargs="*", help="run only these corpus entries")
        s.add_argument("--keep", help="keep the runs' output folders here (default: removed)")
    s = sub.add_parser("compare")
    s.add_argument("old")
    s.add_argument("new")
    s.add_argument("--allow-added", action="store_true")
    a = ap.parse_args()

    if a.cmd == "compare":
        ok = compare(load_records(a.old), load_records(a.new), a.allow_added)
        print("identical" if ok else "DIFFERENT")
        return 0 if ok else 1

    runs_dir = a.keep or tempfile.mkdtemp(prefix="rtsim-regression-")
    try:
        records = run_corpus(os.path.abspath(a.rtsim), os.path.abspath(a.shared),
                             os.path.abspath(runs_dir), a.only)
    finally:
        if not a.keep:
            shutil.rmtree(runs_dir, ignore_errors=True)
    if a.cmd == "record":
        save_records(a.dir, records)
        print(f"recorded {len(records)} runs into {a.dir}")
        return 0
    old = load_records(a.dir)
    if a.only:
        old = {k: v for k, v in old.items() if k in records}
    ok = compare(old, records)
    print(f"{len(records)} runs: " + ("identical to the recording" if ok else "DIFFERENT"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
