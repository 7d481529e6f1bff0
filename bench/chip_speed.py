#!/usr/bin/env python3
"""Simulator speed: how fast rtsim simulates a frame, against the golden model on one thread.

For each scene it runs `rtsim run SCENE --config PRESET --width W --height H` (a child process
per simulation, as SystemC requires) REPEAT times and reports the medians of: simulated chip
cycles per second, simulated rays per second, and simulation wall time / single-thread golden
render time of the same frame. Results go to stdout as a table and to --out as JSON and CSV.

With --callgrind it also profiles one small frame under valgrind's callgrind (repeatable
instruction counts) and prints where the simulation's instructions go, by function.

  bench/chip_speed.py --rtsim build/default/rtsim                   # cornell + terrain:708, 1024x768
  bench/chip_speed.py --scenes cornell --width 256 --height 192 --repeat 3
  bench/chip_speed.py --callgrind --width 64 --height 48
"""
import argparse
import csv
import json
import os
import statistics
import subprocess
import sys
import tempfile


def run_frame(rtsim, scene, preset, width, height, out):
    cmd = [rtsim, "run", scene, "--config", preset, "--width", str(width), "--height",
           str(height), "--out", out]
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
           "--config", preset, "--width", str(width), "--height", str(height), "--out", out]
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
    ap.add_argument("--rtsim", default="build/default/rtsim")
    ap.add_argument("--scenes", nargs="+", default=["cornell", "terrain:708"])
    ap.add_argument("--preset", default="saarcor")
    ap.add_argument("--width", type=int, default=1024)
    ap.add_argument("--height", type=int, default=768)
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--out", default="out/bench_chip_speed")
    ap.add_argument("--callgrind", action="store_true", help="also profile one frame under callgrind")
    ap.add_argument("--top", type=int, default=25, help="functions shown by --callgrind")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for scene in a.scenes:
            runs = []
            for k in range(a.repeat):
                j = run_frame(a.rtsim, scene, a.preset, a.width, a.height,
                              os.path.join(tmp, f"{scene.replace(':', '_')}_{k}"))
                runs.append(j)
            med = lambda f: statistics.median(f(j) for j in runs)
            j = runs[0]
            rows.append({
                "scene": scene,
                "triangles": j["scene"]["triangles"],
                "resolution": f"{a.width}x{a.height}",
                "preset": a.preset,
                "effects": " ".join(j["effects"]["list"]),
                "cycles": j["frame"]["cycles"],
                "chip_fps": j["frame"]["fps"],
                "dram_gbps": j["dram"]["read_gbps"] + j["dram"]["write_gbps"],
                "rays": j["rays"]["total"],
                "sim_wall_s": med(lambda j: j["simulator"]["wall_seconds"]),
                "sim_cycles_per_s": med(lambda j: j["simulator"]["cycles_per_second"]),
                "sim_rays_per_s": med(lambda j: j["simulator"]["rays_per_second"]),
                "golden_1thread_s": med(lambda j: j["golden"]["wall_seconds"]),
                "sim_over_golden": med(lambda j: j["simulator"]["wall_over_golden"]),
                "bit_exact": j["comparison"]["bit_exact"],
                "repeat": a.repeat,
            })
        hdr = ("scene", "triangles", "cycles", "chip_fps", "sim_wall_s", "sim_cycles_per_s",
               "sim_rays_per_s", "golden_1thread_s", "sim_over_golden", "bit_exact")
        print("  ".join(f"{h:>16}" for h in hdr))
        for r in rows:
            print("  ".join(f"{r[h]:>16.4g}" if isinstance(r[h], float) else f"{str(r[h]):>16}"
                            for h in hdr))
        with open(os.path.join(a.out, "chip_speed.json"), "w") as f:
            json.dump(rows, f, indent=2)
        with open(os.path.join(a.out, "chip_speed.csv"), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
            w.writeheader()
            w.writerows(rows)
        print(f"wrote {a.out}/chip_speed.json and .csv")
        if a.callgrind:
            callgrind_profile(a.rtsim, a.scenes[0], a.preset, a.width, a.height, tmp, a.top)


if __name__ == "__main__":
    main()
