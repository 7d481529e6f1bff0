#!/usr/bin/env python3
"""What accuracy costs in time: the `rtsim fidelity` table on the default scene and on a
~1M-triangle scene.

For each scene it runs `rtsim fidelity SCENE --width W --height H --modes MODES --sample S`
(every mode a child process of its own, one after the other so that wall times compare) SEEDS
times with seeds 1..SEEDS, and reports per mode the medians of the wall time, speed-up over
the cycle mode and the errors of fps, DRAM GB/s and cache hit rates against it, plus how often
the 95% interval of the sampled mode covered the cycle mode's value. The tables of every run
and the summary go to --out (JSON, CSV, and each run's fidelity.png).

  bench/fidelity.py --rtsim build/default/rtsim                        # cornell 512x512, terrain:708
  bench/fidelity.py --scenes cornell --seeds 5 --out out/bench-fidelity
  bench/fidelity.py --scenes terrain:708 --width 256 --height 192
"""
import argparse
import csv
import json
import os
import statistics
import subprocess
import sys


def run_fidelity(rtsim, scene, width, height, modes, sample, seed, config, out):
    cmd = [rtsim, "fidelity", scene, "--modes", modes, "--sample", sample, "--seed", str(seed),
           "--out", out]
    if width:
        cmd += ["--width", str(width)]
    if height:
        cmd += ["--height", str(height)]
    if config:
        cmd += ["--config", config]
    env = dict(os.environ, SYSTEMC_DISABLE_COPYRIGHT_MESSAGE="1")
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if proc.returncode not in (0, 1):
        sys.exit(f"fidelity bench: {' '.join(cmd)} failed ({proc.returncode}):\n"
                 f"{proc.stdout}{proc.stderr}")
    print(proc.stdout, end="")
    with open(os.path.join(out, "fidelity.json")) as f:
        return json.load(f)


def covers(ci, value):
    return ci is not None and ci[0] <= value <= ci[1]


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rtsim", default="build/default/rtsim")
    ap.add_argument("--scenes", default="cornell,terrain:708")
    ap.add_argument("--width", type=int, default=0, help="0: the scene's (512x512 for cornell)")
    ap.add_argument("--height", type=int, default=0)
    ap.add_argument("--config", default="", help="preset or TOML file (default: built-in)")
    ap.add_argument("--modes", default="cycle,cycle-sampled,tlm,tlm-sampled,analytic")
    ap.add_argument("--sample", default="1/16")
    ap.add_argument("--seeds", type=int, default=3, help="runs with seeds 1..SEEDS")
    ap.add_argument("--out", default="out/bench-fidelity")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    summary = []
    for scene in a.scenes.split(","):
        runs = []
        for seed in range(1, a.seeds + 1):
            d = os.path.join(a.out, scene.replace(":", "_").replace("/", "_"), f"seed{seed}")
            runs.append(run_fidelity(a.rtsim, scene, a.width, a.height, a.modes, a.sample, seed,
                                     a.config, d))
        modes = [m["mode"] for m in runs[0]["modes"]]
        for mi, mode in enumerate(modes):
            rows = [r["modes"][mi] for r in runs if r["modes"][mi]["ok"]]
            if not rows:
                summary.append({"scene": scene, "mode": mode, "ok": False})
                continue
            ref = [r["modes"][0] for r in runs if r["modes"][mi]["ok"]]
            med = lambda xs: statistics.median(xs) if xs else None
            s = {"scene": scene, "mode": mode, "ok": True, "runs": len(rows),
                 "wall_seconds": med([r["wall_seconds"] for r in rows]),
                 "speedup": med([r["speedup"] for r in rows]),
                 "fps": med([r["fps"]["value"] for r in rows]),
                 "fps_error": med([r["fps"]["error"] for r in rows if r["fps"]["error"] is not None]),
                 "fps_abs_error_max": max([abs(r["fps"]["error"] or 0.0) for r in rows]),
                 "dram_error": med([r["dram_gbps"]["error"] for r in rows
                                    if r["dram_gbps"]["error"] is not None]),
                 "fps_ci_runs": sum(r["fps"]["ci95"] is not None for r in rows),
                 "fps_ci_covers": sum(covers(r["fps"]["ci95"], f["fps"]["value"])
                                      for r, f in zip(rows, ref)),
                 "image_exact": all(bool(r["image_exact"]) for r in rows
                                    if r["image_exact"] is not None)}
            for kind, h in rows[0].get("hit_rates", {}).items():
                s[f"hit_{kind}_error"] = med([r["hit_rates"][kind]["error"] for r in rows
                                              if r["hit_rates"][kind]["error"] is not None])
            summary.append(s)
    with open(os.path.join(a.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    keys = sorted({k for s in summary for k in s}, key=lambda k: (k not in ("scene", "mode"), k))
    with open(os.path.join(a.out, "summary.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(summary)
    print(f"\nmedians over {a.seeds} seed(s); errors against the cycle mode")
    print(f"{'scene':<14} {'mode':<14} {'wall s':>8} {'speed-up':>9} {'fps':>9} {'fps err':>8} "
          f"{'max|err|':>8} {'DRAM err':>8} {'CI covers':>9}")
    for s in summary:
        if not s["ok"]:
            print(f"{s['scene']:<14} {s['mode']:<14} FAILED")
            continue
        err = lambda v: "-" if v is None else f"{100 * v:+.2f}%"
        cov = "-" if not s["fps_ci_runs"] else f"{s['fps_ci_covers']}/{s['fps_ci_runs']}"
        print(f"{s['scene']:<14} {s['mode']:<14} {s['wall_seconds']:8.3f} {s['speedup']:8.1f}x "
              f"{s['fps']:9.2f} {err(s['fps_error']):>8} {100 * s['fps_abs_error_max']:7.2f}% "
              f"{err(s['dram_error']):>8} {cov:>9}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
