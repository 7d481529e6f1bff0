#!/usr/bin/env python3
"""What accuracy costs in time: `rtsim fidelity --seeds N` over scenes x configurations.

For every scene and configuration it runs `rtsim fidelity SCENE --config C --width W --height H
--modes MODES --sample S --seeds N` (the cycle reference once, each sampled mode N times with
seeds 1..N against it, every mode a child process of its own, one after the other so that wall
times compare) and reports per mode: the wall time and speed-up over the cycle mode, the fps
error against it (for the sampled modes: median |error|, the worst error and every seed's), and
how many of the sampled runs' 95% intervals held the cycle mode's fps. The per-case tables go
to --out/<scene>__<config>/, the summary to --out/summary.json, summary.csv and summary.md (the
README's table).

  bench/fidelity.py                                                     # the README's table
  bench/fidelity.py --scenes gears.nff,cornell --configs saarcor --seeds 5 --width 512 --height 384
"""
import argparse
import csv
import json
import os
import statistics
import subprocess
import sys

SHARED = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                       "shared", "scenes"))
DEFAULT_SCENES = ("nff/balls.nff,nff/gears.nff,nff/mount.nff,nff/rings.nff,nff/teapot.nff,"
                  "nff/tetra.nff,nff/tree.nff,obj/cornell_box.obj,cornell")


def scene_path(s):
    """A shared scene's path (nff/gears.nff), else the name as given (built-ins, paths)."""
    p = os.path.join(SHARED, s)
    return p if os.path.exists(p) else s


def run_case(a, scene, config, out):
    cmd = [a.rtsim, "fidelity", scene_path(scene), "--modes", a.modes, "--sample", a.sample,
           "--seeds", str(a.seeds), "--width", str(a.width), "--height", str(a.height),
           "--out", out]
    if config != "default":
        cmd += ["--config", config]
    for opt in ("chunk", "warmup", "cooldown"):
        if getattr(a, "sample_" + opt) is not None:
            cmd += ["--sample-" + opt, str(getattr(a, "sample_" + opt))]
    env = dict(os.environ, SYSTEMC_DISABLE_COPYRIGHT_MESSAGE="1")
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if proc.returncode not in (0, 1):
        sys.exit(f"fidelity bench: {' '.join(cmd)} failed ({proc.returncode}):\n"
                 f"{proc.stdout}{proc.stderr}")
    with open(os.path.join(out, "fidelity.json")) as f:
        return json.load(f)


def summarise(scene, config, table):
    """One row per mode of a case: the full modes as they are, the sampled ones over seeds."""
    rows = []
    modes = table["modes"]
    ref = modes[0]
    for m in modes:
        base = m["mode"].split(".s")[0]
        if base != m["mode"] or base.endswith("-sampled"):
            continue  # the sampled modes come from their seed summaries below
        r = {"scene": scene, "config": config, "mode": m["mode"], "ok": m["ok"]}
        if m["ok"]:
            r.update(wall_seconds=m["wall_seconds"], speedup=m["speedup"],
                     fps_error=m["fps"]["error"], worst_fps_error=m["fps"]["error"])
            band = m["fps"]["ci95"]  # the analytic mode's error band
            if band and m is not ref:
                r.update(runs=1, median_abs_fps_error=abs(m["fps"]["error"]), fps_errors=[m["fps"]["error"]],
                         covered=int(band[0] <= ref["fps"]["value"] <= band[1]),
                         ci_half_width=(band[1] - band[0]) / 2 / m["fps"]["value"])
        rows.append(r)
    for s in table.get("seed_summaries", []):
        runs = [m for m in modes if m["mode"].split(".s")[0] == s["mode"] and m["ok"]]
        rows.append({"scene": scene, "config": config, "mode": s["mode"], "ok": s["runs"] > 0,
                     "runs": s["runs"],
                     "wall_seconds": statistics.median([m["wall_seconds"] for m in runs]),
                     "speedup": s["median_speedup"],
                     "median_abs_fps_error": s["median_abs_fps_error"],
                     "worst_fps_error": s["worst_fps_error"],
                     "fps_errors": s["fps_errors"],
                     "covered": s["covered"],
                     "ci_half_width": statistics.median(
                         [(m["fps"]["ci95"][1] - m["fps"]["ci95"][0]) / 2 / m["fps"]["value"]
                          for m in runs if m["fps"]["ci95"]])})
    return rows


def pct(v):
    return "-" if v is None else f"{100 * v:+.1f}%"


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rtsim", default="build/default/rtsim")
    ap.add_argument("--scenes", default=DEFAULT_SCENES,
                    help="comma-separated: shared scenes (nff/gears.nff), built-ins, paths")
    ap.add_argument("--configs", default="default,saarcor,rpu")
    ap.add_argument("--width", type=int, default=256)
    ap.add_argument("--height", type=int, default=256)
    ap.add_argument("--modes", default="cycle,cycle-sampled,tlm,tlm-sampled,analytic")
    ap.add_argument("--sample", default="1/16")
    ap.add_argument("--seeds", type=int, default=5)
    for opt in ("chunk", "warmup", "cooldown"):
        ap.add_argument("--sample-" + opt, type=int,
                        help=f"the sampled modes' --sample-{opt} (default: rtsim run's)")
    ap.add_argument("--out", default="out/bench-fidelity")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows = []
    cases = [(s, c) for s in a.scenes.split(",") for c in a.configs.split(",")]
    for k, (scene, config) in enumerate(cases, 1):
        tag = f"{scene}__{config}".replace("/", "_").replace(":", "_")
        print(f"[{k}/{len(cases)}] {scene} {config}", file=sys.stderr, flush=True)
        rows += summarise(scene, config, run_case(a, scene, config, os.path.join(a.out, tag)))
    with open(os.path.join(a.out, "summary.json"), "w") as f:
        json.dump({"width": a.width, "height": a.height, "sample": a.sample, "seeds": a.seeds,
                   "sample_chunk": a.sample_chunk, "sample_warmup": a.sample_warmup,
                   "sample_cooldown": a.sample_cooldown, "rows": rows}, f, indent=2)
    design = "".join(f", --sample-{o} {getattr(a, 'sample_' + o)}"
                     for o in ("chunk", "warmup", "cooldown")
                     if getattr(a, "sample_" + o) is not None)
    keys = ["scene", "config", "mode", "ok", "runs", "wall_seconds", "speedup", "fps_error",
            "median_abs_fps_error", "worst_fps_error", "covered", "ci_half_width"]
    with open(os.path.join(a.out, "summary.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    lines = [f"{a.width}x{a.height}, --sample {a.sample}{design}, seeds 1-{a.seeds}; fps errors against "
             "the cycle mode of the same frame (sampled: median |error| / worst over the seeds)",
             "",
             "| scene | config | mode | speed-up | fps error | worst | 95% CI (analytic: band) held | half-width |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if not r["ok"]:
            lines.append(f"| {r['scene']} | {r['config']} | {r['mode']} | FAILED | | | | |")
            continue
        if "runs" in r:
            lines.append(f"| {r['scene']} | {r['config']} | {r['mode']} | {r['speedup']:.1f}x | "
                         f"{100 * r['median_abs_fps_error']:.1f}% | {pct(r['worst_fps_error'])} | "
                         f"{r['covered']}/{r['runs']} | {100 * r['ci_half_width']:.1f}% |")
        else:
            lines.append(f"| {r['scene']} | {r['config']} | {r['mode']} | {r['speedup']:.1f}x | "
                         f"{pct(r['fps_error'])} | | | |")
    # The worst cases beside the medians, over every case.
    for mode in ("cycle-sampled", "tlm-sampled", "tlm", "analytic"):
        sel = [r for r in rows if r["mode"] == mode and r["ok"]]
        if not sel:
            continue
        worst = max(sel, key=lambda r: abs(r["worst_fps_error"]))
        held = sum(r.get("covered", 0) for r in sel)
        runs = sum(r.get("runs", 0) for r in sel)
        lines.append("")
        lines.append(f"- {mode}: median speed-up {statistics.median([r['speedup'] for r in sel]):.1f}x "
                     f"(worst {min(r['speedup'] for r in sel):.1f}x); worst fps error "
                     f"{pct(worst['worst_fps_error'])} ({worst['scene']}, {worst['config']})"
                     + (f"; intervals held the cycle value in {held} of {runs} runs" if runs else ""))
    text = "\n".join(lines) + "\n"
    with open(os.path.join(a.out, "summary.md"), "w") as f:
        f.write(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
