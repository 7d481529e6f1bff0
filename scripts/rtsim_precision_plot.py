#!/usr/bin/env python3
"""Plot the precision.csv of `rtsim precision` as a PNG (run by `rtsim precision`).

Three panels, one bar per format: image PSNR against the fp64 render (dB; identical images
are drawn at the top of the axis and labelled "exact"), extra traversal steps and intersection
tests over fp64 (%), and the relative datapath area of the traversal step and the triangle test
(fp32 = 1). Exit status: 0 written, 2 bad arguments or file, 3 matplotlib missing.
"""
import argparse
import math
import sys

from rtsim_plotting import fail, pyplot, read_table

WHO = "rtsim precision plot"


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("csv")
    ap.add_argument("--out", required=True)
    ap.add_argument("--title", default="rtsim precision")
    a = ap.parse_args()
    need = ["format", "psnr_db", "extra_traversal_steps", "extra_intersection_tests",
            "traversal_area", "intersection_area"]
    rows = read_table(WHO, a.csv, need, "formats")
    plt = pyplot(WHO)

    names = [r["format"] for r in rows]
    psnr = [float(r["psnr_db"]) for r in rows]
    finite = [p for p in psnr if math.isfinite(p)]
    top = (max(finite) if finite else 60.0) + 10.0
    x = range(len(rows))
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    ax = axes[0]
    bars = ax.bar(x, [p if math.isfinite(p) else top for p in psnr], color="tab:blue")
    for b, p in zip(bars, psnr):
        ax.text(b.get_x() + b.get_width() / 2, b.get_height(), "exact" if not math.isfinite(p)
                else f"{p:.1f}", ha="center", va="bottom", fontsize=8)
    ax.set_ylabel("PSNR vs fp64 (dB, 8-bit sRGB)")
    ax.set_ylim(0, top * 1.1)
    ax = axes[1]
    w = 0.4
    ax.bar([i - w / 2 for i in x], [100 * float(r["extra_traversal_steps"]) for r in rows], w,
           label="traversal steps")
    ax.bar([i + w / 2 for i in x], [100 * float(r["extra_intersection_tests"]) for r in rows], w,
           label="intersection tests")
    ax.axhline(0, color="black", linewidth=0.5)
    ax.set_ylabel("extra work vs fp64 (%)")
    ax.legend(fontsize=8)
    ax = axes[2]
    ax.bar([i - w / 2 for i in x], [float(r["traversal_area"]) for r in rows], w,
           label="traversal step")
    ax.bar([i + w / 2 for i in x], [float(r["intersection_area"]) for r in rows], w,
           label="triangle test")
    ax.axhline(1, color="black", linewidth=0.5)
    ax.set_ylabel("datapath area (fp32 chip = 1)")
    ax.legend(fontsize=8)
    for ax in axes:
        ax.set_xticks(list(x))
        ax.set_xticklabels(names, rotation=30, ha="right", fontsize=8)
    fig.suptitle(a.title)
    fig.tight_layout()
    fig.savefig(a.out, dpi=100)
    return 0


if __name__ == "__main__":
    sys.exit(main())
