#!/usr/bin/env python3
"""The approximate modes' own cost: the packet model's time against one golden frame.

For each frame (SCENE,WIDTH,HEIGHT,PRESET; {shared} is the shared scenes folder, PRESET
"default" the built-in configuration), each mode (analytic, tlm) and each thread count of the
packet model (`--model-threads`), it runs `rtsim run SCENE --fidelity MODE --model-threads T`
REPEAT times, the thread counts interleaved, and reports the median and the worst of
fidelity.wall_seconds / golden.wall_seconds: the model's own time (without setup, the golden
render and the hit check) over the single-thread golden render of the same frame, both
measured in the same process. Results go to stdout as a table and to --out as JSON and CSV.

  bench/model_cost.py --rtsim build/default/rtsim                 # cornell 512x512, analytic
  bench/model_cost.py --frames cornell,512,512,saarcor --modes analytic,tlm --repeat 5
"""
import argparse
import csv
import json
import os
import statistics
import subprocess
import sys
import tempfile

from bench_frames import parse_frame

DEFAULT_FRAMES = ["cornell,512,512,default"]


def run_once(rtsim, scene, width, height, preset, mode, threads, out):
    cmd = [rtsim, "run", scene, "--width", str(width), "--height", str(height),
           "--fidelity", mode, "--model-threads", str(threads), "--out", out]
    if preset != "default":
        cmd += ["--config", preset]
    env = dict(os.environ, SYSTEMC_DISABLE_COPYRIGHT_MESSAGE="1")
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if proc.returncode != 0:
        sys.exit(f"model_cost: {' '.join(cmd)} failed ({proc.returncode}):\n"
                 f"{proc.stdout}{proc.stderr}")
    with open(os.path.join(out, "stats.json")) as f:
        s = json.load(f)
    return s["fidelity"]["wall_seconds"], s["golden"]["wall_seconds"]


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--rtsim", default=os.path.join(here, "..", "build", "default", "rtsim"))
    ap.add_argument("--shared", default=os.path.join(here, "..", "..", "shared", "scenes"))
    ap.add_argument("--frames", default=";".join(DEFAULT_FRAMES),
                    help="SCENE,WIDTH,HEIGHT,PRESET;... (default %(default)s)")
    ap.add_argument("--modes", default="analytic", help="comma-separated: analytic, tlm")
    ap.add_argument("--threads", default=f"1,{os.cpu_count() or 1}",
                    help="packet-model thread counts, comma-separated (default 1 and all cores)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", default=os.path.join("out", "bench_model_cost"))
    a = ap.parse_args()
    if a.repeat < 1:
        sys.exit("model_cost: --repeat must be at least 1")
    modes = [m for m in a.modes.split(",") if m]
    for m in modes:
        if m not in ("analytic", "tlm"):
            sys.exit(f"model_cost: mode '{m}': expected analytic or tlm")
    try:
        threads = sorted({int(t) for t in a.threads.split(",") if t})
    except ValueError:
        sys.exit(f"model_cost: --threads '{a.threads}': expected integers")
    if not threads or threads[0] < 1:
        sys.exit("model_cost: --threads: every count must be at least 1")
    frames = [parse_frame(f, a.shared, "model_cost") for f in a.frames.split(";") if f]
    os.makedirs(a.out, exist_ok=True)

    rows = []
    total = len(frames) * len(modes) * len(threads) * a.repeat
    done = 0
    with tempfile.TemporaryDirectory() as tmp:
        for scene, w, h, preset in frames:
            for mode in modes:
                ratios = {t: [] for t in threads}
                walls = {t: [] for t in threads}
                for _ in range(a.repeat):
                    for t in threads:  # interleaved: the host's noise falls on every count
                        model, golden = run_once(a.rtsim, scene, w, h, preset, mode, t, tmp)
                        ratios[t].append(model / golden)
                        walls[t].append(model)
                        done += 1
                        print(f"\r[{done}/{total}] {os.path.basename(scene)} {mode} "
                              f"{t} thread(s)", end="", file=sys.stderr, flush=True)
                for t in threads:
                    rows.append({
                        "scene": scene, "width": w, "height": h, "config": preset,
                        "mode": mode, "model_threads": t,
                        "model_seconds_median": statistics.median(walls[t]),
                        "over_golden_median": statistics.median(ratios[t]),
                        "over_golden_worst": max(ratios[t]),
                        "over_golden_runs": ratios[t],
                    })
    print(file=sys.stderr)
    print("| frame | config | mode | model threads | model s (median) | / golden (median) "
          "| / golden (worst) |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {os.path.basename(r['scene'])} {r['width']}x{r['height']} | {r['config']} "
              f"| {r['mode']} | {r['model_threads']} | {r['model_seconds_median']:.3f} "
              f"| {r['over_golden_median']:.2f} | {r['over_golden_worst']:.2f} |")
    with open(os.path.join(a.out, "model_cost.json"), "w") as f:
        json.dump(rows, f, indent=1)
    with open(os.path.join(a.out, "model_cost.csv"), "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=[k for k in rows[0] if k != "over_golden_runs"])
        wr.writeheader()
        for r in rows:
            wr.writerow({k: v for k, v in r.items() if k != "over_golden_runs"})


if __name__ == "__main__":
    main()
