#!/usr/bin/env python3
"""Writes tests/data/gltf/animated_instances.gltf: the animated two-level test scene.

One cube mesh used by four nodes (one object, four instances) and a floor mesh; a parent node
turns its two children (one of them mirrored) with a LINEAR rotation channel, a third cube
moves with a LINEAR translation channel and a fourth changes size with a STEP scale channel.
The camera is a node inside the scene's bounds (above the floor, below the cubes' tops).
Run it again after changing it; the file is small and committed.
"""
import base64
import json
import math
import struct
import sys
from pathlib import Path


def cube():
    """12 triangles of the unit cube [-0.5, 0.5]^3, outward normals, unshared vertices."""
    pos, nrm, idx = [], [], []
    faces = [((1, 0, 0), (0, 1, 0)), ((-1, 0, 0), (0, 0, 1)), ((0, 1, 0), (0, 0, 1)),
             ((0, -1, 0), (1, 0, 0)), ((0, 0, 1), (1, 0, 0)), ((0, 0, -1), (0, 1, 0))]
    for n, u in faces:
        v = (n[1] * u[2] - n[2] * u[1], n[2] * u[0] - n[0] * u[2], n[0] * u[1] - n[1] * u[0])
        base = len(pos)
        for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            pos.append(tuple(0.5 * n[k] + 0.5 * su * u[k] + 0.5 * sv * v[k] for k in range(3)))
            nrm.append(n)
        idx += [base, base + 1, base + 2, base, base + 2, base + 3]
    return pos, nrm, idx


def main():
    out = Path(sys.argv[1] if len(sys.argv) > 1 else
               Path(__file__).resolve().parent.parent / "tests/data/gltf/animated_instances.gltf")
    blob = bytearray()
    views, accessors = [], []

    def add(data, fmt, count, gltf_type, comp=5126, minmax=None):
        while len(blob) % 4:
            blob.append(0)
        offset = len(blob)
        for item in data:
            blob.extend(struct.pack(fmt, *item) if isinstance(item, tuple) else
                        struct.pack(fmt, item))
        views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(blob) - offset})
        acc = {"bufferView": len(views) - 1, "componentType": comp, "count": count,
               "type": gltf_type}
        if minmax:
            acc["min"], acc["max"] = minmax
        accessors.append(acc)
        return len(accessors) - 1

    pos, nrm, idx = cube()
    cube_pos = add(pos, "<3f", len(pos), "VEC3", minmax=([-0.5] * 3, [0.5] * 3))
    cube_nrm = add(nrm, "<3f", len(nrm), "VEC3")
    cube_idx = add(idx, "<H", len(idx), "SCALAR", comp=5123)
    floor = [(-10, -1.5, -10), (10, -1.5, -10), (10, -1.5, 10), (-10, -1.5, 10)]
    floor_pos = add(floor, "<3f", 4, "VEC3", minmax=([-10, -1.5, -10], [10, -1.5, 10]))
    floor_idx = add([0, 2, 1, 0, 3, 2], "<H", 6, "SCALAR", comp=5123)

    times = add([0.0, 1.0, 2.0], "<f", 3, "SCALAR", minmax=([0.0], [2.0]))
    turn = [(0.0, math.sin(a / 2), 0.0, math.cos(a / 2)) for a in (0.0, math.pi / 2, math.pi)]
    turn_values = add(turn, "<4f", 3, "VEC4")
    move_values = add([(0, 0, -3), (0, 1, -1), (0, 0, 1)], "<3f", 3, "VEC3")
    size_values = add([(1, 1, 1), (1.5, 0.5, 1.5), (1, 1, 1)], "<3f", 3, "VEC3")

    gltf = {
        "asset": {"version": "2.0", "generator": "rtsim scripts/make_animated_gltf.py"},
        "scene": 0,
        "scenes": [{"nodes": [0, 3, 4, 5, 6]}],
        "nodes": [
            {"name": "spinner", "children": [1, 2]},
            {"name": "cube right", "mesh": 0, "translation": [2.5, 0, 0]},
            {"name": "cube left, mirrored", "mesh": 0, "translation": [-2.5, 0, 0],
             "scale": [-1, 1.5, 1]},
            {"name": "cube mover", "mesh": 0, "translation": [0, 0, -3]},
            {"name": "cube pulse", "mesh": 0, "translation": [0, 0, 3.5]},
            {"name": "floor", "mesh": 1},
            {"name": "camera", "camera": 0, "translation": [0, 0.5, 6.0]},
        ],
        "cameras": [{"type": "perspective",
                     "perspective": {"yfov": 1.2, "znear": 0.05, "aspectRatio": 1.333333}}],
        "meshes": [
            {"name": "cube", "primitives": [{"attributes": {"POSITION": cube_pos,
                                                            "NORMAL": cube_nrm},
                                             "indices": cube_idx, "material": 0}]},
            {"name": "floor", "primitives": [{"attributes": {"POSITION": floor_pos},
                                              "indices": floor_idx, "material": 1}]},
        ],
        "materials": [
            {"name": "cube", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.3, 0.2, 1],
                                                      "metallicFactor": 0.0,
                                                      "roughnessFactor": 0.5}},
            {"name": "floor", "pbrMetallicRoughness": {"baseColorFactor": [0.7, 0.7, 0.7, 1],
                                                       "metallicFactor": 0.0}},
        ],
        "animations": [{
            "name": "motion",
            "samplers": [{"input": times, "output": turn_values, "interpolation": "LINEAR"},
                         {"input": times, "output": move_values, "interpolation": "LINEAR"},
                         {"input": times, "output": size_values, "interpolation": "STEP"}],
            "channels": [{"sampler": 0, "target": {"node": 0, "path": "rotation"}},
                         {"sampler": 1, "target": {"node": 3, "path": "translation"}},
                         {"sampler": 2, "target": {"node": 4, "path": "scale"}}],
        }],
        "buffers": [{"byteLength": len(blob),
                     "uri": "data:application/octet-stream;base64," +
                            base64.b64encode(bytes(blob)).decode()}],
        "bufferViews": views,
        "accessors": accessors,
    }
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(gltf, indent=1) + "\n")
    print(f"wrote {out} ({out.stat().st_size} bytes)")


if __name__ == "__main__":
    main()
