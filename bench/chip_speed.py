#!/usr/bin/env python3
"""Simulator speed: how fast rtsim simulates a frame, against the golden model on one thread.

For each frame (SCENE,WIDTH,HEIGHT,PRESET; {shared} is the shared scenes folder, PRESET
"default" the built-in configuration) it runs `rtsim run SCENE --config PRESET --width W
--height H --sample-every 0` (a child process per simulation, as SystemC requires) REPEAT
times and reports the medians of: simulated chip cycles per second, simulated rays per
second, unit evaluations per simulated cycle (edges the activity-driven scheduler ran,
rtl_model/scheduler.h) and simulation wall time / single-thread golden render time of the
same frame. With --baseline OTHER_RTSIM the same frames also run under another build (say,
the commit before a speed-up), interleaved, and the table adds its wall time, the speed-up
and whether the two agree on the frame's cycles. Results go to stdout as a table and to --out
as JSON and CSV.

With --callgrind it also profiles one small frame under valgrind's callgrind (repeatable
instruction counts) and prints where the simulation's instructions go, by function.

  bench/chip_speed.py --rtsim build/default/rtsim           # the issue's frames (below)
  bench/chip_speed.py --frames cornell,256,192,saarcor --repeat 3
  bench/chip_speed.py --baseline /tmp/before/rtsim          # before / after in one run
  bench/chip_speed.py --callgrind --frames cornell,64,48,saarcor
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


DEFAULT_FRAMES = [
    "cornell,1024,768,saarcor",
    "terrain:708,1024,768,saarcor",
    "{shared}/nff/rings.nff,128,128,saarcor",
    "{shared}/nff/rings.nff,256,256,saarcor",
    "cornell,512,512,default",
]



def run_frame(rtsim, scene, preset, width, height, out):
    cmd = [rtsim, "run", scene, "--width", str(width), "--height", str(height),
           "--sample-every", "0", "--out", out]
    if preset != "default":
        cmd += ["--config", preset]
    env = dict(os.environ, SYSTEMC_DISABLE_COPYRIGHT_MESSAGE="1")
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if proc.returncode not in (0, 1):
        sys.exit(f"chip_speed: {' '.join(cmd)} failed ({proc.returncode}):\n{proc.stdout}{proc.stderr}")
    with open(os.path.join(out, "stats.json")) as f:
        return json.load(f)


def callgrind_profile(rtsim, scene, preset, width, height, workdir, top):
    out = os.path.join(workdir, "callgrind_run")
    prof = os.path.join(workdir, "callgrind.out")
    cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={prof}", rtsim, "run", scene,
           "--width", str(width), "--height", str(height), "--sample-every", "0", "--out", out]
    if preset != "default":
        cmd += ["--config", preset]
    subprocess.run(cmd, capture_output=True, text=True,
                   env=dict(os.environ, SYSTEMC_DISABLE_COPYRIGHT_MESSAGE="1"))
    ann = subprocess.run(["callgrind_annotate", "--inclusive=no", prof], capture_output=True,
                         text=True).stdout
    lines = [l for l in ann.splitlines() if l.strip()]
    print(f"\ncallgrind: self instructions by function, {scene} {width}x{height} ({preset})")
    shown = 0
    for l in lines:
        if "PROGRAM TOTALS" in l or (shown and shown < top and ":" in l):
            print("  " + l.strip()[:150])
            shown += 1
        elif "file:function" in l:
            shown = 1
        if shown >= top:
            break


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--rtsim", default="build/default/rtsim")
    ap.add_argument("--baseline", help="another rtsim build to time on the same frames")
    ap.add_argument("--frames", nargs="+", default=DEFAULT_FRAMES,
                    help="SCENE,WIDTH,HEIGHT,PRESET each (default: the frames of issue 13)")
    ap.add_argument("--shared", default=os.path.normpath(os.path.join(here, "..", "..", "shared", "scenes")))
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--out", default="out/bench_chip_speed")
    ap.add_argument("--callgrind", action="store_true", help="also profile the first frame under callgrind")
    ap.add_argument("--top", type=int, default=25, help="functions shown by --callgrind")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    frames = [parse_frame(f, a.shared, "chip_speed") for f in a.frames]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n, (scene, width, height, preset) in enumerate(frames):
            runs, base = [], []
            for k in range(a.repeat):
                runs.append(run_frame(a.rtsim, scene, preset, width, height,
                                      os.path.join(tmp, f"f{n}_{k}")))
                if a.baseline:
                    base.append(run_frame(a.baseline, scene, preset, width, height,
                                          os.path.join(tmp, f"b{n}_{k}")))
            med = lambda js, f: statistics.median(f(j) for j in js)
            j = runs[0]
            sim = lambda key: med(runs, lambda j: j["simulator"][key])
            row = {
                "scene": os.path.basename(scene),
                "triangles": j["scene"]["triangles"],
                "resolution": f"{width}x{height}",
                "preset": preset,
                "effects": " ".join(j["effects"]["list"]),
                "cycles": j["frame"]["cycles"],
                "chip_fps": j["frame"]["fps"],
                "dram_gbps": j["dram"]["read_gbps"] + j["dram"]["write_gbps"],
                "rays": j["rays"]["total"],
                "sim_wall_s": sim("wall_seconds"),
                "sim_cycles_per_s": sim("cycles_per_second"),
                "sim_rays_per_s": sim("rays_per_second"),
                "evals_per_cycle": sim("evaluations_per_cycle") if "evaluations_per_cycle" in j["simulator"] else float("nan"),
                "golden_1thread_s": med(runs, lambda j: j["golden"]["wall_seconds"]),
                "sim_over_golden": sim("wall_over_golden"),
                "bit_exact": j["comparison"]["bit_exact"],
                "repeat": a.repeat,
            }
            if a.baseline:
                b = base[0]
                row["baseline_wall_s"] = med(base, lambda j: j["simulator"]["wall_seconds"])
                row["baseline_over_golden"] = med(base, lambda j: j["simulator"]["wall_over_golden"])
                row["speedup"] = row["baseline_wall_s"] / row["sim_wall_s"] if row["sim_wall_s"] else float("nan")
                row["same_cycles"] = b["frame"]["cycles"] == j["frame"]["cycles"]
            rows.append(row)
            print(f"[{n + 1}/{len(frames)}] {row['scene']} {row['resolution']} {preset}: "
                  f"{row['sim_over_golden']:.1f}x golden", file=sys.stderr, flush=True)
        hdr = ["scene", "resolution", "preset", "cycles", "sim_wall_s", "sim_cycles_per_s",
               "evals_per_cycle", "golden_1thread_s", "sim_over_golden", "bit_exact"]
        if a.baseline:
            hdr += ["baseline_wall_s", "baseline_over_golden", "speedup", "same_cycles"]
        print("  ".join(f"{h:>16}" for h in hdr))
        for r in rows:
            print("  ".join(f"{r[h]:>16.4g}" if isinstance(r[h], float) else f"{str(r[h]):>16}"
                            for h in hdr))
        ratios = sorted(r["sim_over_golden"] for r in rows)
        print(f"simulation / golden: median {statistics.median(ratios):.1f}x, worst {ratios[-1]:.1f}x")
        with open(os.path.join(a.out, "chip_speed.json"), "w") as f:
            json.dump(rows, f, indent=2)
        with open(os.path.join(a.out, "chip_speed.csv"), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
            w.writeheader()
            w.writerows(rows)
        print(f"wrote {a.out}/chip_speed.json and .csv")
        if a.callgrind:
            scene, width, height, preset = frames[0]
            callgrind_profile(a.rtsim, scene, preset, width, height, tmp, a.top)


if __name__ == "__main__":
    main()
