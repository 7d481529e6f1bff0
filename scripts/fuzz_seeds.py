#!/usr/bin/env python3
"""Write the seed corpus of one fuzz target (fuzz/) into a folder: the shared scenes, the
configurations and sweeps of configs/, the test data, and traces recorded by rtsim on a tiny
frame. A scene that names other files (a glTF's buffers, an OBJ's MTL and textures) becomes one
input with a "#rtsim-fuzz-file NAME" section per file (fuzz/fuzz_support.h). Inputs above
--max-bytes are cut at a line boundary where the format allows it (NFF, OBJ: every prefix of
whole lines is a file) and left out otherwise.

  scripts/fuzz_seeds.py TARGET OUT_DIR [--rtsim build/fuzz/rtsim] [--max-bytes 131072]
"""
import argparse
import hashlib
import json
import re
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SHARED = ROOT.parent / "shared" / "scenes"
DATA = ROOT / "tests" / "data"
MARKER = b"#rtsim-fuzz-file "


def files(folder, *patterns):
    out = []
    for p in patterns:
        out += sorted(folder.glob(p)) if folder.is_dir() else []
    return out


def bundle(main, extras):
    """The main file's bytes and a section per existing extra file."""
    data = main.read_bytes()
    for name in extras:
        f = main.parent / name
        if re.fullmatch(r"[A-Za-z0-9._-]{1,64}", name) and f.is_file():
            data += b"\n" + MARKER + name.encode() + b"\n" + f.read_bytes()
    return data


def gltf_seeds():
    for f in files(SHARED / "gltf", "*.gltf") + files(DATA, "*.gltf"):
        try:
            doc = json.loads(f.read_text())
        except ValueError:
            yield f.name, f.read_bytes()  # a malformed test file is a seed as it is
            continue
        uris = [x.get("uri", "") for key in ("buffers", "images") for x in doc.get(key, [])]
        yield f.name, bundle(f, [u for u in uris if u and not u.startswith("data:")])


def obj_seeds():
    for f in files(SHARED / "obj", "*.obj") + files(DATA, "*.obj"):
        extras = []
        for m in re.findall(rb"^mtllib\s+(\S+)", f.read_bytes(), re.M):
            extras.append(m.decode())
            mtl = f.parent / m.decode()
            if mtl.is_file():
                extras += [t.decode() for t in re.findall(rb"^\s*map_\w+\s+(\S+)", mtl.read_bytes(), re.M)]
        yield f.name, bundle(f, extras)


def set_lines(table, prefix=""):
    for k, v in table.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            yield from set_lines(v, key + ".")
        elif isinstance(v, bool):
            yield f"{key}={'true' if v else 'false'}"
        elif not isinstance(v, list):
            yield f"{key}={v}"


def config_set_seeds():
    for f in files(ROOT / "configs", "*.toml"):
        with open(f, "rb") as fh:
            yield f.stem + ".set", "\n".join(set_lines(tomllib.load(fh))).encode()


def recorded_traces(rtsim, flag, name):
    """A memory or ray trace of a tiny frame under each preset, recorded by rtsim."""
    with tempfile.TemporaryDirectory() as tmp:
        for preset in ["", "saarcor", "rpu"]:
            out = Path(tmp) / (preset or "default")
            cmd = [rtsim, "run", "cornell", "--width", "4", "--height", "4", "--no-cache",
                   "--out", str(out), flag, str(out / name)]
            if preset:
                cmd += ["--config", preset]
            r = subprocess.run(cmd, capture_output=True, text=True)
            if r.returncode != 0:
                sys.exit(f"fuzz_seeds: {' '.join(cmd)} failed:\n{r.stderr}")
            yield f"{preset or 'default'}-{name}", (out / name).read_bytes()


def seeds(target, rtsim):
    if target == "gltf":
        yield from gltf_seeds()
    elif target == "glb":
        for f in files(SHARED / "gltf", "*.glb") + files(DATA, "*.glb"):
            yield f.name, f.read_bytes()
    elif target == "obj":
        yield from obj_seeds()
    elif target == "nff":
        for f in files(SHARED / "nff", "*.nff") + files(DATA, "*.nff"):
            yield f.name, f.read_bytes()
    elif target == "config_toml":
        for f in files(ROOT / "configs", "*.toml"):
            yield f.name, f.read_bytes()
    elif target == "config_set":
        yield from config_set_seeds()
    elif target == "sweep":
        for f in files(ROOT / "configs" / "sweeps", "*.toml"):
            yield f.name, f.read_bytes()
    elif target == "ray_trace":
        yield from recorded_traces(rtsim, "--record-rays", "rays.rtrays")
    elif target == "mem_trace":
        yield from recorded_traces(rtsim, "--mem-trace", "mem.rtmt")
    elif target == "golden_packets":
        # Binary triangles-and-packets inputs (fuzz/targets/golden_packets.cpp): the hand-made
        # ones of the regression folder.
        for f in files(ROOT / "tests" / "data" / "fuzz" / "golden_packets", "*"):
            yield f.name, f.read_bytes()
    else:
        sys.exit(f"fuzz_seeds: no target '{target}'")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("target")
    ap.add_argument("out_dir")
    ap.add_argument("--rtsim", default=str(ROOT / "build" / "fuzz" / "rtsim"))
    ap.add_argument("--max-bytes", type=int, default=131072)
    a = ap.parse_args()
    out = Path(a.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    count = 0
    for name, data in seeds(a.target, a.rtsim):
        if len(data) > a.max_bytes:
            if a.target not in ("nff", "obj"):
                continue
            data = data[: data.rfind(b"\n", 0, a.max_bytes) + 1]
        digest = hashlib.sha1(data).hexdigest()[:12]
        (out / f"seed-{name}-{digest}").write_bytes(data)
        count += 1
    print(f"fuzz_seeds: {count} seeds for {a.target} in {out}")


if __name__ == "__main__":
    main()
