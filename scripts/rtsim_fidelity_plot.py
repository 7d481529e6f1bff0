#!/usr/bin/env python3
"""Plot the fidelity.csv of `rtsim fidelity` as a PNG (run by `rtsim fidelity`).

Three panels, one bar per mode: the speed-up over the cycle mode (log scale), the error of the
fps estimate against the cycle mode (%, with the 95% interval where the mode samples), and the
error of the DRAM bandwidth estimate (%, likewise). Failed modes are left out and named in the
title. Exit status: 0 written, 2 bad arguments or file, 3 matplotlib missing.
"""
import argparse
import math
import sys

from rtsim_plotting import fail, pyplot, read_table

WHO = "rtsim fidelity plot"


def num(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("csv")
    ap.add_argument("--out", required=True)
    ap.add_argument("--title", default="rtsim fidelity")
    a = ap.parse_args()
    need = ["mode", "ok", "speedup", "fps", "fps_error", "fps_ci_low", "fps_ci_high",
            "dram_gbps", "dram_error", "dram_ci_low", "dram_ci_high"]
    rows = read_table(WHO, a.csv, need, "modes")
    plt = pyplot(WHO)

    failed = [r["mode"] for r in rows if r["ok"] != "1"]
    rows = [r for r in rows if r["ok"] == "1"]
    if not rows:
        fail(WHO, f"{a.csv}: every mode failed")
    ref = rows[0]
    names = [r["mode"] for r in rows]
    x = range(len(rows))
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))

    ax = axes[0]
    speed = [num(r["speedup"]) for r in rows]
    ax.bar(x, speed, color="#4c72b0")
    ax.set_yscale("log")
    ax.set_ylabel("speed-up over cycle (wall time)")
    for i, s in enumerate(speed):
        ax.annotate(f"{s:.1f}x", (i, s), ha="center", va="bottom", fontsize=8)

    def error_panel(ax, value, err, lo, hi, reference, label):
        errs = [100.0 * (num(r[err]) if r is not ref else 0.0) for r in rows]
        low, high = [], []
        refv = num(ref[value])
        for r, e in zip(rows, errs):
            l, h = num(r[lo]), num(r[hi])
            if math.isfinite(l) and math.isfinite(h) and refv > 0:
                low.append(max(0.0, e - 100.0 * (l / refv - 1.0)))
                high.append(max(0.0, 100.0 * (h / refv - 1.0) - e))
            else:
                low.append(0.0)
                high.append(0.0)
        ax.bar(x, errs, yerr=[low, high], capsize=4, color="#dd8452")
        ax.axhline(0.0, color="black", linewidth=0.8)
        ax.set_ylabel(label)
        for i, e in enumerate(errs):
            ax.annotate(f"{e:+.2f}%", (i, e), ha="center", va="bottom", fontsize=8)

    error_panel(axes[1], "fps", "fps_error", "fps_ci_low", "fps_ci_high", ref,
                "fps error vs cycle (%, 95% CI)")
    error_panel(axes[2], "dram_gbps", "dram_error", "dram_ci_low", "dram_ci_high", ref,
                "DRAM GB/s error vs cycle (%, 95% CI)")
    for ax in axes:
        ax.set_xticks(list(x))
        ax.set_xticklabels(names, rotation=20)
        ax.grid(axis="y", alpha=0.3)
    title = a.title + (f" (failed: {', '.join(failed)})" if failed else "")
    fig.suptitle(title)
    fig.tight_layout()
    try:
        fig.savefig(a.out, dpi=110)
    except OSError as e:
        fail(WHO, f"{a.out}: cannot write: {e.strerror}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
