#!/usr/bin/env python3
"""Writes the small glTF / GLB seed files in fuzz/seeds/gltf/ (run from anywhere).

Each file is valid and exercises one feature of the importer, so that the fuzzer starts
from inputs that reach deep into it: the documents mirror the builders of
crates/scene/tests/gltf_import.rs (a triangle, the "rich" document, sparse accessors,
strips and fans, matrices, instancing, extras), as .gltf with base64 data: URIs and as
.glb with a BIN chunk. The output is deterministic; the files are committed.
"""

import base64
import json
import math
import struct
from pathlib import Path

OUT = Path(__file__).resolve().parent / "gltf"


class Doc:
    """One binary buffer with its views and accessors, as in the Rust tests."""

    def __init__(self):
        self.bin = bytearray()
        self.views = []
        self.accessors = []

    def view(self, data, stride=None):
        while len(self.bin) % 4:
            self.bin.append(0)
        view = {"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data)}
        if stride:
            view["byteStride"] = stride
        self.bin += data
        self.views.append(view)
        return len(self.views) - 1

    def accessor(self, acc):
        self.accessors.append(acc)
        return len(self.accessors) - 1

    def positions(self, values):
        v = self.view(b"".join(struct.pack("<3f", *p) for p in values))
        mins = [min(p[k] for p in values) for k in range(3)]
        maxs = [max(p[k] for p in values) for k in range(3)]
        return self.accessor(
            {"bufferView": v, "componentType": 5126, "count": len(values),
             "type": "VEC3", "min": mins, "max": maxs})

    def normals(self, values):
        v = self.view(b"".join(struct.pack("<3f", *p) for p in values))
        return self.accessor(
            {"bufferView": v, "componentType": 5126, "count": len(values), "type": "VEC3"})

    def indices(self, values, fmt="H"):
        component = {"B": 5121, "H": 5123, "I": 5125}[fmt]
        v = self.view(struct.pack("<%d%s" % (len(values), fmt), *values))
        return self.accessor(
            {"bufferView": v, "componentType": component, "count": len(values),
             "type": "SCALAR"})

    def document(self, rest, glb):
        root = {"asset": {"version": "2.0"}}
        if self.bin:
            buffer = {"byteLength": len(self.bin)}
            if not glb:
                buffer["uri"] = ("data:application/octet-stream;base64,"
                                 + base64.b64encode(bytes(self.bin)).decode())
            root["buffers"] = [buffer]
        if self.views:
            root["bufferViews"] = self.views
        if self.accessors:
            root["accessors"] = self.accessors
        root.update(rest)
        return json.dumps(root, separators=(",", ":")).encode()

    def gltf(self, rest):
        return self.document(rest, glb=False)

    def glb(self, rest):
        body = self.document(rest, glb=True)
        while len(body) % 4:
            body += b" "
        out = struct.pack("<4sII", b"glTF", 2, 0)
        out += struct.pack("<I4s", len(body), b"JSON") + body
        if self.bin:
            data = bytes(self.bin)
            while len(data) % 4:
                data += b"\0"
            out += struct.pack("<I4s", len(data), b"BIN\0") + data
        return out[:8] + struct.pack("<I", len(out)) + out[12:]


TRIANGLE = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
QUAD = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]]


def triangle():
    doc = Doc()
    p = doc.positions(TRIANGLE)
    i = doc.indices([0, 1, 2])
    rest = {"meshes": [{"name": "tri", "primitives": [{"attributes": {"POSITION": p},
                                                       "indices": i}]}],
            "nodes": [{"name": "n", "mesh": 0}], "scenes": [{"nodes": [0]}]}
    return doc, rest


def rich():
    doc = Doc()
    p = doc.positions(QUAD)
    n = doc.normals([[0.0, 0.0, 1.0]] * 4)
    i = doc.indices([0, 1, 2, 2, 3, 0])
    rest = {
        "scene": 0, "scenes": [{"nodes": [0]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.25, 1, 1]}}],
        "meshes": [{"name": "quad", "primitives": [
            {"attributes": {"POSITION": p, "NORMAL": n}, "indices": i, "material": 0},
            {"attributes": {"POSITION": p, "NORMAL": n}, "mode": 5}]}],
        "nodes": [
            {"name": "top", "children": [1, 2], "translation": [1, 2, 3]},
            {"mesh": 0, "rotation": [0, 0, 0.38268343, 0.9238795]},
            {"name": "hidden", "mesh": 0, "scale": [1, -2, 3],
             "extras": {"riss": {"visible": False}}}]}
    return doc, rest


def strips_and_fans():
    doc = Doc()
    p = doc.positions([[math.cos(k * 0.7), math.sin(k * 0.7), 0.0] for k in range(6)])
    strip = doc.indices([0, 1, 2, 3, 4, 5], "B")
    fan = doc.indices([0, 1, 2, 3, 4, 5], "I")
    rest = {"meshes": [{"primitives": [
        {"attributes": {"POSITION": p}, "indices": strip, "mode": 5},
        {"attributes": {"POSITION": p}, "indices": fan, "mode": 6},
        {"attributes": {"POSITION": p}, "mode": 4},
        {"attributes": {"POSITION": p}, "mode": 1}]}],
        "nodes": [{"mesh": 0}]}
    return doc, rest


def sparse():
    doc = Doc()
    base = doc.positions([[0.0, 0.0, 0.0]] * 3)
    targets = doc.view(struct.pack("<2H", 1, 2))
    values = doc.view(struct.pack("<6f", 1, 0, 0, 5, 5, 5))
    doc.accessors[base]["sparse"] = {
        "count": 2, "indices": {"bufferView": targets, "componentType": 5123},
        "values": {"bufferView": values}}
    doc.accessors[base]["max"] = [5, 5, 5]
    zero = doc.accessor({"componentType": 5126, "count": 3, "type": "VEC3",
                         "min": [0, 0, 0], "max": [1, 1, 0],
                         "sparse": {"count": 2,
                                    "indices": {"bufferView": targets,
                                                "componentType": 5123},
                                    "values": {"bufferView": values}}})
    rest = {"meshes": [{"primitives": [{"attributes": {"POSITION": base}},
                                       {"attributes": {"POSITION": zero}}]}],
            "nodes": [{"mesh": 0}]}
    return doc, rest


def matrices_and_instances():
    doc = Doc()
    p = doc.positions(QUAD)
    i = doc.indices([0, 1, 2, 0, 2, 3])
    c, s = math.cos(0.5), math.sin(0.5)
    rotation_scale = [2 * c, 2 * s, 0, 0, -s, c, 0, 0, 0, 0, 1, 0, 4, 5, 6, 1]
    shear = [1, 0, 0, 0, 0.5, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
    singular = [0] * 15 + [1]
    rest = {
        "scene": 1,
        "scenes": [{"nodes": [3]}, {"nodes": [0, 4]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [2, -1, 0.5, 1]}}],
        "meshes": [{"name": "m", "primitives": [{"attributes": {"POSITION": p},
                                                 "indices": i, "material": 0}]}],
        "nodes": [
            {"name": "a", "mesh": 0, "matrix": rotation_scale, "children": [1, 2]},
            {"name": "b", "mesh": 0, "matrix": shear},
            {"name": "c", "mesh": 0, "matrix": singular},
            {"name": "other scene", "mesh": 0},
            {"name": "chain", "children": [5]},
            {"children": [6], "rotation": [0, 0.7071068, 0, 0.7071068]},
            {"mesh": 0, "scale": [0, 1, 1], "translation": [1e6, 0, 0]}]}
    return doc, rest


def strided():
    doc = Doc()
    interleaved = b"".join(struct.pack("<3f3f", *p, 0.0, 0.0, 1.0) for p in QUAD)
    v = doc.view(interleaved, stride=24)
    p = doc.accessor({"bufferView": v, "componentType": 5126, "count": 4, "type": "VEC3",
                      "min": [0, 0, 0], "max": [1, 1, 0]})
    n = doc.accessor({"bufferView": v, "byteOffset": 12, "componentType": 5126,
                      "count": 4, "type": "VEC3"})
    i = doc.indices([0, 1, 2, 0, 2, 3], "I")
    rest = {"meshes": [{"primitives": [{"attributes": {"POSITION": p, "NORMAL": n},
                                        "indices": i}]}],
            "nodes": [{"mesh": 0, "extras": {"riss": {"visible": 1}}}]}
    return doc, rest


def everything_else():
    """The parts riss does not import (animations, skins, cameras, textures, morph
    targets, extensions), which the gltf crate still deserializes and validates."""
    doc = Doc()
    p = doc.positions(TRIANGLE)
    n = doc.normals([[0.0, 0.0, 1.0]] * 3)
    i = doc.indices([0, 1, 2])
    times = doc.view(struct.pack("<2f", 0.0, 1.0))
    t = doc.accessor({"bufferView": times, "componentType": 5126, "count": 2,
                      "type": "SCALAR", "min": [0], "max": [1]})
    moves = doc.view(struct.pack("<6f", 0, 0, 0, 1, 0, 0))
    m = doc.accessor({"bufferView": moves, "componentType": 5126, "count": 2, "type": "VEC3"})
    bind = doc.view(struct.pack("<16f", *[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]))
    ibm = doc.accessor({"bufferView": bind, "componentType": 5126, "count": 1, "type": "MAT4"})
    png = ("data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42"
           "mP8z8DwHwAFBQIAX8jx0gAAAABJRU5ErkJggg==")
    rest = {
        "extensionsUsed": ["KHR_materials_unlit", "KHR_texture_transform"],
        "scene": 0, "scenes": [{"name": "s", "nodes": [0, 2]}],
        "cameras": [{"type": "perspective",
                     "perspective": {"yfov": 0.8, "znear": 0.1, "zfar": 100}},
                    {"type": "orthographic",
                     "orthographic": {"xmag": 1, "ymag": 1, "znear": 0.1, "zfar": 10}}],
        "images": [{"uri": png}],
        "samplers": [{"magFilter": 9729, "minFilter": 9987, "wrapS": 33648}],
        "textures": [{"source": 0, "sampler": 0}],
        "materials": [{"name": "tex", "extensions": {"KHR_materials_unlit": {}},
                       "pbrMetallicRoughness": {"baseColorTexture": {"index": 0},
                                                "metallicFactor": 0.5},
                       "normalTexture": {"index": 0, "scale": 1}, "alphaMode": "MASK",
                       "doubleSided": True}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": p, "NORMAL": n},
                                    "indices": i, "material": 0,
                                    "targets": [{"POSITION": m}]}],
                    "weights": [0.5]}],
        "skins": [{"joints": [1], "inverseBindMatrices": ibm, "skeleton": 1}],
        "animations": [{"channels": [{"sampler": 0, "target": {"node": 1, "path": "translation"}}],
                        "samplers": [{"input": t, "output": m, "interpolation": "LINEAR"}]}],
        "nodes": [{"name": "skinned", "mesh": 0, "skin": 0, "children": [1]},
                  {"name": "joint"},
                  {"name": "camera", "camera": 0, "translation": [0, 0, 5]}],
        "extras": {"note": "seed"}}
    return doc, rest


def no_meshes():
    doc = Doc()
    rest = {"scenes": [{"nodes": [0]}], "nodes": [{"name": "empty", "children": [1]},
                                                  {"name": "leaf"}]}
    return doc, rest


def main():
    OUT.mkdir(exist_ok=True)
    for name, make in [("triangle", triangle), ("rich", rich),
                       ("strips_and_fans", strips_and_fans), ("sparse", sparse),
                       ("matrices_and_instances", matrices_and_instances),
                       ("strided", strided), ("everything_else", everything_else),
                       ("no_meshes", no_meshes)]:
        doc, rest = make()
        (OUT / (name + ".gltf")).write_bytes(doc.gltf(rest))
        (OUT / (name + ".glb")).write_bytes(doc.glb(rest))


if __name__ == "__main__":
    main()
