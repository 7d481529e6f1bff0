#!/usr/bin/env python3
"""Writes the two-level test scenes into tests/data/gltf/ (or the folder given):

animated_instances.gltf: one cube mesh used by four nodes (one object, four instances) and a
floor mesh; a parent node turns its two children (one of them mirrored) with a LINEAR rotation
channel, a third cube moves with a LINEAR translation channel and a fourth changes size with a
STEP scale channel. The camera is a node inside the scene's bounds (above the floor, below the
cubes' tops).

hard_instances.gltf: the hard cases of transforms for the chip, all 10^5 from the origin (a
parent node carries them and the camera there): a mirrored cube, a cube flattened to 1e-5 on
one axis, a sheared cube (a matrix), a cube turned 45 degrees with a non-uniform scale, a cube
scaled by 1e-6 on the axis the camera looks along, the floor and a point light (shadow rays).
Run it again after changing it; the files are small and committed.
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


class Builder:
    """The buffer, views and accessors of one glTF file, with the two meshes (cube, floor)."""

    def __init__(self):
        self.blob = bytearray()
        self.views, self.accessors = [], []
        pos, nrm, idx = cube()
        self.cube_pos = self.add(pos, "<3f", len(pos), "VEC3", minmax=([-0.5] * 3, [0.5] * 3))
        self.cube_nrm = self.add(nrm, "<3f", len(nrm), "VEC3")
        self.cube_idx = self.add(idx, "<H", len(idx), "SCALAR", comp=5123)
        floor = [(-10, -1.5, -10), (10, -1.5, -10), (10, -1.5, 10), (-10, -1.5, 10)]
        self.floor_pos = self.add(floor, "<3f", 4, "VEC3", minmax=([-10, -1.5, -10], [10, -1.5, 10]))
        self.floor_idx = self.add([0, 2, 1, 0, 3, 2], "<H", 6, "SCALAR", comp=5123)

    def add(self, data, fmt, count, gltf_type, comp=5126, minmax=None):
        blob = self.blob
        while len(blob) % 4:
            blob.append(0)
        offset = len(blob)
        for item in data:
            blob.extend(struct.pack(fmt, *item) if isinstance(item, tuple) else
                        struct.pack(fmt, item))
        self.views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(blob) - offset})
        acc = {"bufferView": len(self.views) - 1, "componentType": comp, "count": count,
               "type": gltf_type}
        if minmax:
            acc["min"], acc["max"] = minmax
        self.accessors.append(acc)
        return len(self.accessors) - 1

    def write(self, out, scene_nodes, nodes, animations, lights=None):
        gltf = {
            "asset": {"version": "2.0", "generator": "rtsim scripts/make_animated_gltf.py"},
            "scene": 0,
            "scenes": [{"nodes": scene_nodes}],
            "nodes": nodes,
            "cameras": [{"type": "perspective",
                         "perspective": {"yfov": 1.2, "znear": 0.05, "aspectRatio": 1.333333}}],
            "meshes": [
                {"name": "cube", "primitives": [{"attributes": {"POSITION": self.cube_pos,
                                                                "NORMAL": self.cube_nrm},
                                                 "indices": self.cube_idx, "material": 0}]},
                {"name": "floor", "primitives": [{"attributes": {"POSITION": self.floor_pos},
                                                  "indices": self.floor_idx, "material": 1}]},
            ],
            "materials": [
                {"name": "cube", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.3, 0.2, 1],
                                                          "metallicFactor": 0.0,
                                                          "roughnessFactor": 0.5}},
                {"name": "floor", "pbrMetallicRoughness": {"baseColorFactor": [0.7, 0.7, 0.7, 1],
                                                           "metallicFactor": 0.0}},
            ],
        }
        if animations:
            gltf["animations"] = animations
        if lights:
            gltf["extensionsUsed"] = ["KHR_lights_punctual"]
            gltf["extensions"] = {"KHR_lights_punctual": {"lights": lights}}
        gltf["buffers"] = [{"byteLength": len(self.blob),
                            "uri": "data:application/octet-stream;base64," +
                                   base64.b64encode(bytes(self.blob)).decode()}]
        gltf["bufferViews"] = self.views
        gltf["accessors"] = self.accessors
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(gltf, indent=1) + "\n")
        print(f"wrote {out} ({out.stat().st_size} bytes)")


def animated(out):
    b = Builder()
    times = b.add([0.0, 1.0, 2.0], "<f", 3, "SCALAR", minmax=([0.0], [2.0]))
    turn = [(0.0, math.sin(a / 2), 0.0, math.cos(a / 2)) for a in (0.0, math.pi / 2, math.pi)]
    turn_values = b.add(turn, "<4f", 3, "VEC4")
    move_values = b.add([(0, 0, -3), (0, 1, -1), (0, 0, 1)], "<3f", 3, "VEC3")
    size_values = b.add([(1, 1, 1), (1.5, 0.5, 1.5), (1, 1, 1)], "<3f", 3, "VEC3")
    nodes = [
        {"name": "spinner", "children": [1, 2]},
        {"name": "cube right", "mesh": 0, "translation": [2.5, 0, 0]},
        {"name": "cube left, mirrored", "mesh": 0, "translation": [-2.5, 0, 0],
         "scale": [-1, 1.5, 1]},
        {"name": "cube mover", "mesh": 0, "translation": [0, 0, -3]},
        {"name": "cube pulse", "mesh": 0, "translation": [0, 0, 3.5]},
        {"name": "floor", "mesh": 1},
        {"name": "camera", "camera": 0, "translation": [0, 0.5, 6.0]},
    ]
    animations = [{
        "name": "motion",
        "samplers": [{"input": times, "output": turn_values, "interpolation": "LINEAR"},
                     {"input": times, "output": move_values, "interpolation": "LINEAR"},
                     {"input": times, "output": size_values, "interpolation": "STEP"}],
        "channels": [{"sampler": 0, "target": {"node": 0, "path": "rotation"}},
                     {"sampler": 1, "target": {"node": 3, "path": "translation"}},
                     {"sampler": 2, "target": {"node": 4, "path": "scale"}}],
    }]
    b.write(out, [0, 3, 4, 5, 6], nodes, animations)


def hard(out):
    b = Builder()
    far = 1.0e5
    c, s = math.cos(math.pi / 8), math.sin(math.pi / 8)  # a 45-degree turn as a quaternion
    nodes = [
        {"name": "far away", "translation": [far, 0, -far], "children": [1, 2, 3, 4, 5, 6, 7]},
        {"name": "cube mirrored", "mesh": 0, "translation": [-2.5, 0, 0], "scale": [-1, 1, 1]},
        {"name": "cube flat", "mesh": 0, "translation": [-1, 1.5, 0], "scale": [1.5, 1.0e-5, 1.5]},
        # Column-major: x' = x + 0.6 y, y' = y, z' = z + 0.3 x (a shear), moved to (0.5, 0, -1).
        {"name": "cube sheared", "mesh": 0,
         "matrix": [1, 0, 0.3, 0, 0.6, 1, 0, 0, 0, 0, 1, 0, 0.5, 0, -1, 1]},
        {"name": "cube turned, squeezed", "mesh": 0, "translation": [2.5, 0.2, 0],
         "rotation": [s, 0, 0, c], "scale": [0.5, 2.0, 1.0]},
        {"name": "cube thin in view", "mesh": 0, "translation": [0, -0.8, 1.5],
         "scale": [2.0, 0.3, 1.0e-6]},
        {"name": "floor", "mesh": 1},
        {"name": "camera", "camera": 0, "translation": [0, 0.5, 6.0]},
        # A point light above and in front: shadow rays (any hit) cross the instances too.
        {"name": "light", "translation": [1.0, 4.0, 3.0],
         "extensions": {"KHR_lights_punctual": {"light": 0}}},
    ]
    nodes[0]["children"].append(8)
    lights = [{"type": "point", "color": [1, 1, 1], "intensity": 60.0}]
    b.write(out, [0], nodes, [], lights)


def main():
    folder = (Path(sys.argv[1]) if len(sys.argv) > 1 else
              Path(__file__).resolve().parent.parent / "tests/data/gltf")
    animated(folder / "animated_instances.gltf")
    hard(folder / "hard_instances.gltf")


if __name__ == "__main__":
    main()
