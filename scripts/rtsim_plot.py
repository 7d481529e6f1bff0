#!/usr/bin/env python3
"""Plot a results.csv of `rtsim sweep` as a PNG (run by `rtsim plot`).

Kinds:
  line    y against x, one line per value of --by (x numeric: sorted)
  bar     y for each x value, bars grouped by --by
  pareto  y (default frame.fps) against x (default the total cache KiB: area.cache_kib, else
          the sum of the caches.*.size_kib columns), the Pareto front (no other run has both
          more y and less x) marked

Only rows whose status is ok or differs are plotted. Exit status: 0 written, 2 bad arguments or
columns (named), 3 matplotlib missing.
"""
import argparse
import csv
import os
import sys


def fail(msg, status=2):
    print(f"rtsim plot: error: {msg}", file=sys.stderr)
    sys.exit(status)


def number(text):
    try:
        return float(text)
    except ValueError:
        return None


def read_rows(path):
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            rows = list(reader)
            columns = reader.fieldnames or []
    except OSError as e:
        fail(f"{path}: cannot read: {e.strerror}")
    if not columns:
        fail(f"{path}: empty file (expected a results.csv with a header)")
    done = [r for r in rows if r.get("status", "ok") in ("ok", "differs")]
    if not done:
        fail(f"{path}: no completed runs to plot (status ok or differs)")
    return columns, done


def need_column(path, columns, name, what):
    if name not in columns:
        fail(f"{path}: {what} column '{name}' is not in the file (columns: {', '.join(columns)})")


def sort_key(value):
    n = number(value)
    return (0, n, "") if n is not None else (1, 0.0, value)


def area_of(row, columns):
    if "area.cache_kib" in columns and number(row["area.cache_kib"]) is not None:
        return number(row["area.cache_kib"])
    sizes = [number(row[c]) for c in columns if c.startswith("caches.") and c.endswith(".size_kib")]
    sizes = [s for s in sizes if s is not None]
    return sum(sizes) if sizes else None


def pareto_front(points):
    """Indices of points (x, y) that no other point dominates (x no larger, y no smaller,
    one of them strictly)."""
    front = []
    for i, (x, y) in enumerate(points):
        dominated = any((x2 <= x and y2 >= y) and (x2 < x or y2 > y)
                        for j, (x2, y2) in enumerate(points) if j != i)
        if not dominated:
            front.append(i)
    return sorted(front, key=lambda i: points[i][0])


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv")
    ap.add_argument("--x")
    ap.add_argument("--y")
    ap.add_argument("--by")
    ap.add_argument("--kind", choices=["line", "bar", "pareto"], default="line")
    ap.add_argument("--title")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()

    columns, rows = read_rows(a.csv)
    if a.kind != "pareto":
        if not a.x or not a.y:
            fail(f"--kind {a.kind} needs --x KEY and --y STAT")
        need_column(a.csv, columns, a.x, "--x")
    y = a.y or "frame.fps"
    need_column(a.csv, columns, y, "--y")
    if a.by:
        need_column(a.csv, columns, a.by, "--by")
    for r in rows:
        if number(r[y]) is None:
            fail(f"{a.csv}: run {r.get('index', '?')}: --y column '{y}' is not a number "
                 f"('{r[y]}')")

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        fail("matplotlib is not installed (Debian: apt-get install python3-matplotlib)", 3)

    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=100)
    groups = {}
    for r in rows:
        groups.setdefault(r[a.by] if a.by else "", []).append(r)
    group_names = sorted(groups, key=sort_key)

    if a.kind == "line":
        for g in group_names:
            pts = sorted(groups[g], key=lambda r: sort_key(r[a.x]))
            xs = [number(r[a.x]) if number(r[a.x]) is not None else r[a.x] for r in pts]
            ax.plot(xs, [number(r[y]) for r in pts], marker="o",
                    label=f"{a.by}={g}" if a.by else None)
        ax.set_xlabel(a.x)
        numeric_x = all(number(r[a.x]) is not None for r in rows)
        if numeric_x:
            xs = sorted({number(r[a.x]) for r in rows})
            if len(xs) > 2 and xs[0] > 0 and xs[-1] / xs[0] >= 16:
                ax.set_xscale("log", base=2)
    elif a.kind == "bar":
        xs = sorted({r[a.x] for r in rows}, key=sort_key)
        width = 0.8 / max(1, len(group_names))
        for gi, g in enumerate(group_names):
            means = []
            for xv in xs:
                vals = [number(r[y]) for r in groups[g] if r[a.x] == xv]
                means.append(sum(vals) / len(vals) if vals else 0.0)
            pos = [i + (gi - (len(group_names) - 1) / 2) * width for i in range(len(xs))]
            ax.bar(pos, means, width=width, label=f"{a.by}={g}" if a.by else None)
        ax.set_xticks(range(len(xs)))
        ax.set_xticklabels(xs)
        ax.set_xlabel(a.x)
    else:
        xname = a.x or "total cache KiB"
        pts = []
        for r in rows:
            xv = number(r[a.x]) if a.x else area_of(r, columns)
            if xv is None:
                fail(f"{a.csv}: run {r.get('index', '?')}: no {xname} (no area.cache_kib or "
                     "caches.*.size_kib column)")
            pts.append((xv, number(r[y]), r))
        for g in group_names:
            sel = [(p[0], p[1]) for p in pts if (p[2][a.by] if a.by else "") == g]
            ax.scatter([p[0] for p in sel], [p[1] for p in sel], alpha=0.7,
                       label=f"{a.by}={g}" if a.by else "runs")
        front = pareto_front([(p[0], p[1]) for p in pts])
        ax.plot([pts[i][0] for i in front], [pts[i][1] for i in front], color="red",
                marker="D", linestyle="-", label="Pareto front")
        ax.set_xlabel(xname)
        print(f"Pareto front: {len(front)} of {len(pts)} runs: "
              + ", ".join(f"run {pts[i][2].get('index', '?')}" for i in front))
    ax.set_ylabel(y)
    ax.set_title(a.title or (f"{y} vs {a.x or 'total cache KiB'}" + (f" by {a.by}" if a.by else "")))
    ax.grid(True, alpha=0.3)
    if a.by or a.kind == "pareto":
        ax.legend(fontsize="small")
    fig.tight_layout()
    tmp = a.out + ".tmp.png"
    try:
        fig.savefig(tmp)
        os.replace(tmp, a.out)
    except OSError as e:
        fail(f"{a.out}: cannot write: {e.strerror}")
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
