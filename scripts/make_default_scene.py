#!/usr/bin/env python3
"""Writes assets/default_scene.gltf, the scene riss opens when no file is given.

A small robot-arm assembly with a real hierarchy, so that picking through the hierarchy,
local coordinates, non-uniform and negative scale and instancing can all be tried on it:

    assembly                      (no mesh)
      base_plate                  box 3 x 0.2 x 2
        bolt_0 .. bolt_3          one shared "bolt" cylinder mesh, 4 instances
        service_cover             hidden (extras riss.visible = false)
        column                    cylinder, 16 segments, 1.6 high
          shoulder                "joint" cylinder, rotated to lie along Z
          arm                     rotated 30 degrees about Y (the column axis)
            elbow                 "joint" again (shared mesh)
            forearm               rotated -25 degrees about Z, scale (1, 0.7, 1.3)
              wrist               "joint" again
              gripper             wedge (triangular prism)
                finger_left       "finger" box
                finger_right      the same mesh mirrored: scale (1, 1, -1)

Every mesh is a triangle list (one primitive, u16 indices) with flat normals on boxes and
the wedge, smooth side normals and flat caps on cylinders. Triangle order is fixed by this
script, so tests may rely on it:

- box(min, max): 12 triangles, two per face, faces in the order +X, -X, +Y, -Y, +Z, -Z.
  Each face is the quad (p0, p1, p2, p3) counter-clockwise seen from outside, split as
  (p0, p1, p2), (p0, p2, p3).
- cylinder(radius, y0, y1, segments): along +Y; first 2 * segments side triangles
  (segment k: two triangles), then `segments` top-cap triangles, then `segments`
  bottom-cap triangles.
- wedge: two triangles (the end caps), then three quads (6 triangles).

Only the Python standard library is used (json, struct, base64, math). Run it from the
repository root:  python3 scripts/make_default_scene.py
"""

import base64
import json
import math
import os
import struct

SEGMENTS = 16


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def normalize(v):
    length = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    return (v[0] / length, v[1] / length, v[2] / length)


class MeshBuilder:
    """Collects positions, normals and triangle indices of one mesh."""

    def __init__(self):
        self.positions = []
        self.normals = []
        self.indices = []

    def vertex(self, position, normal):
        self.positions.append(tuple(float(c) for c in position))
        self.normals.append(tuple(float(c) for c in normal))
        return len(self.positions) - 1

    def flat_polygon(self, points):
        """A convex planar polygon, counter-clockwise seen from its front, fanned from
        its first point; flat normal."""
        normal = normalize(cross(sub(points[1], points[0]), sub(points[2], points[0])))
        first = [self.vertex(p, normal) for p in points]
        for k in range(1, len(first) - 1):
            self.indices += [first[0], first[k], first[k + 1]]


def box(lo, hi):
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    m = MeshBuilder()
    # +X, -X, +Y, -Y, +Z, -Z; each counter-clockwise seen from outside.
    m.flat_polygon([(x1, y0, z1), (x1, y0, z0), (x1, y1, z0), (x1, y1, z1)])
    m.flat_polygon([(x0, y0, z0), (x0, y0, z1), (x0, y1, z1), (x0, y1, z0)])
    m.flat_polygon([(x0, y1, z1), (x1, y1, z1), (x1, y1, z0), (x0, y1, z0)])
    m.flat_polygon([(x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1)])
    m.flat_polygon([(x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)])
    m.flat_polygon([(x1, y0, z0), (x0, y0, z0), (x0, y1, z0), (x1, y1, z0)])
    return m


def cylinder(radius, y0, y1, segments=SEGMENTS):
    m = MeshBuilder()

    def ring(k):
        angle = 2.0 * math.pi * (k % segments) / segments
        return math.cos(angle), math.sin(angle)

    # Side: segment k spans angles k..k+1 (x = r cos, z = r sin). The quad
    # (bottom k+1, bottom k, top k, top k+1) is counter-clockwise seen from outside;
    # check_outward below verifies every face of every mesh.
    for k in range(segments):
        c0, s0 = ring(k)
        c1, s1 = ring(k + 1)
        b0 = m.vertex((radius * c0, y0, radius * s0), (c0, 0.0, s0))
        b1 = m.vertex((radius * c1, y0, radius * s1), (c1, 0.0, s1))
        t0 = m.vertex((radius * c0, y1, radius * s0), (c0, 0.0, s0))
        t1 = m.vertex((radius * c1, y1, radius * s1), (c1, 0.0, s1))
        m.indices += [b1, b0, t0, b1, t0, t1]
    # Top cap (+Y): seen from above, counter-clockwise means decreasing angle here.
    centre = m.vertex((0.0, y1, 0.0), (0.0, 1.0, 0.0))
    top = [m.vertex((radius * ring(k)[0], y1, radius * ring(k)[1]), (0.0, 1.0, 0.0)) for k in range(segments)]
    for k in range(segments):
        m.indices += [centre, top[(k + 1) % segments], top[k]]
    # Bottom cap (-Y).
    centre = m.vertex((0.0, y0, 0.0), (0.0, -1.0, 0.0))
    bottom = [m.vertex((radius * ring(k)[0], y0, radius * ring(k)[1]), (0.0, -1.0, 0.0)) for k in range(segments)]
    for k in range(segments):
        m.indices += [centre, bottom[k], bottom[(k + 1) % segments]]
    return m


def wedge(length, height, z0, z1):
    """A prism along Z whose profile is the right triangle (0,-h/2) (length,0) (0,h/2)
    pointing along +X."""
    a, b, c = (0.0, -height / 2), (length, 0.0), (0.0, height / 2)
    m = MeshBuilder()
    m.flat_polygon([(a[0], a[1], z1), (b[0], b[1], z1), (c[0], c[1], z1)])  # +Z cap
    m.flat_polygon([(a[0], a[1], z0), (c[0], c[1], z0), (b[0], b[1], z0)])  # -Z cap
    m.flat_polygon([(a[0], a[1], z0), (b[0], b[1], z0), (b[0], b[1], z1), (a[0], a[1], z1)])
    m.flat_polygon([(b[0], b[1], z0), (c[0], c[1], z0), (c[0], c[1], z1), (b[0], b[1], z1)])
    m.flat_polygon([(c[0], c[1], z0), (a[0], a[1], z0), (a[0], a[1], z1), (c[0], c[1], z1)])
    return m


def check_outward(name, mesh):
    """Every face normal of a closed convex mesh points away from its centroid."""
    n = len(mesh.positions)
    centre = tuple(sum(p[i] for p in mesh.positions) / n for i in range(3))
    for t in range(0, len(mesh.indices), 3):
        a, b, c = (mesh.positions[i] for i in mesh.indices[t:t + 3])
        normal = cross(sub(b, a), sub(c, a))
        mid = tuple((a[i] + b[i] + c[i]) / 3 for i in range(3))
        outward = sub(mid, centre)
        assert sum(normal[i] * outward[i] for i in range(3)) > 0, (name, t // 3)


def quat_axis_angle(axis, degrees):
    axis = normalize(axis)
    half = math.radians(degrees) / 2
    s = math.sin(half)
    return [axis[0] * s, axis[1] * s, axis[2] * s, math.cos(half)]


def main():
    meshes = [
        ("plate", box((-1.5, -0.1, -1.0), (1.5, 0.1, 1.0)), (0.45, 0.47, 0.5, 1.0)),
        ("bolt", cylinder(0.08, 0.0, 0.06), (0.8, 0.8, 0.82, 1.0)),
        ("cover", box((-0.4, 0.0, -0.3), (0.4, 0.15, 0.3)), (0.2, 0.6, 0.3, 1.0)),
        ("column", cylinder(0.2, 0.0, 1.6), (0.15, 0.35, 0.8, 1.0)),
        ("joint", cylinder(0.15, -0.15, 0.15), (0.25, 0.25, 0.28, 1.0)),
        ("arm", box((0.0, -0.1, -0.12), (1.2, 0.1, 0.12)), (0.95, 0.5, 0.1, 1.0)),
        ("forearm", box((0.0, -0.08, -0.1), (1.0, 0.08, 0.1)), (0.95, 0.8, 0.15, 1.0)),
        ("palm", wedge(0.3, 0.24, -0.14, 0.14), (0.8, 0.15, 0.15, 1.0)),
        ("finger", box((0.0, -0.03, 0.0), (0.3, 0.03, 0.05)), (0.1, 0.7, 0.35, 1.0)),
    ]
    for name, mesh, _ in meshes:
        check_outward(name, mesh)
    mesh_index = {name: i for i, (name, _, _) in enumerate(meshes)}

    # (name, parent, mesh, translation, rotation quaternion, scale, visible)
    joint_along_z = quat_axis_angle((1, 0, 0), 90)
    nodes = [
        ("assembly", None, None, None, None, None, True),
        ("base_plate", "assembly", "plate", [0, 0.1, 0], None, None, True),
        ("bolt_0", "base_plate", "bolt", [1.3, 0.1, 0.8], None, None, True),
        ("bolt_1", "base_plate", "bolt", [-1.3, 0.1, 0.8], None, None, True),
        ("bolt_2", "base_plate", "bolt", [-1.3, 0.1, -0.8], None, None, True),
        ("bolt_3", "base_plate", "bolt", [1.3, 0.1, -0.8], None, None, True),
        ("service_cover", "base_plate", "cover", [-0.9, 0.1, 0.0], None, None, False),
        ("column", "base_plate", "column", [0, 0.1, 0], None, None, True),
        ("shoulder", "column", "joint", [0, 1.5, 0], joint_along_z, None, True),
        ("arm", "column", "arm", [0, 1.5, 0], quat_axis_angle((0, 1, 0), 30), None, True),
        ("elbow", "arm", "joint", [1.2, 0, 0], joint_along_z, [0.8, 0.8, 0.8], True),
        ("forearm", "arm", "forearm", [1.2, 0, 0], quat_axis_angle((0, 0, 1), -25), [1.0, 0.7, 1.3], True),
        ("wrist", "forearm", "joint", [1.0, 0, 0], joint_along_z, [0.6, 0.6, 0.6], True),
        ("gripper", "forearm", "palm", [1.0, 0, 0], None, None, True),
        ("finger_left", "gripper", "finger", [0.25, 0, 0.05], None, None, True),
        ("finger_right", "gripper", "finger", [0.25, 0, -0.05], None, [1, 1, -1], True),
    ]
    node_index = {n[0]: i for i, n in enumerate(nodes)}

    # One buffer: per mesh positions, normals (float32 VEC3), indices (uint16 SCALAR).
    blob = bytearray()
    buffer_views, accessors, gltf_meshes, materials = [], [], [], []

    def add_view(data, target):
        while len(blob) % 4:
            blob.append(0)
        buffer_views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data), "target": target})
        blob.extend(data)
        return len(buffer_views) - 1

    for name, mesh, colour in meshes:
        positions = b"".join(struct.pack("<3f", *p) for p in mesh.positions)
        normals = b"".join(struct.pack("<3f", *n) for n in mesh.normals)
        assert max(mesh.indices) < 65536
        indices = struct.pack("<%dH" % len(mesh.indices), *mesh.indices)
        # min/max as the f32 values stored, as the specification asks.
        stored = [struct.unpack("<3f", struct.pack("<3f", *p)) for p in mesh.positions]
        lo = [min(p[i] for p in stored) for i in range(3)]
        hi = [max(p[i] for p in stored) for i in range(3)]
        accessors.append({"bufferView": add_view(positions, 34962), "componentType": 5126,
                          "count": len(mesh.positions), "type": "VEC3", "min": lo, "max": hi})
        accessors.append({"bufferView": add_view(normals, 34962), "componentType": 5126,
                          "count": len(mesh.normals), "type": "VEC3"})
        accessors.append({"bufferView": add_view(indices, 34963), "componentType": 5123,
                          "count": len(mesh.indices), "type": "SCALAR"})
        materials.append({"name": name, "pbrMetallicRoughness": {
            "baseColorFactor": list(colour), "metallicFactor": 0.0, "roughnessFactor": 0.8}})
        base = len(accessors) - 3
        gltf_meshes.append({"name": name, "primitives": [{
            "attributes": {"POSITION": base, "NORMAL": base + 1}, "indices": base + 2,
            "material": len(materials) - 1, "mode": 4}]})
    while len(blob) % 4:
        blob.append(0)

    gltf_nodes = []
    for name, parent, mesh, translation, rotation, scale, visible in nodes:
        node = {"name": name}
        if mesh is not None:
            node["mesh"] = mesh_index[mesh]
        if translation is not None:
            node["translation"] = [float(c) for c in translation]
        if rotation is not None:
            node["rotation"] = rotation
        if scale is not None:
            node["scale"] = [float(c) for c in scale]
        children = [node_index[n[0]] for n in nodes if n[1] == name]
        if children:
            node["children"] = children
        if not visible:
            node["extras"] = {"riss": {"visible": False}}
        gltf_nodes.append(node)

    document = {
        "asset": {"version": "2.0", "generator": "riss scripts/make_default_scene.py"},
        "scene": 0,
        "scenes": [{"name": "default", "nodes": [node_index["assembly"]]}],
        "nodes": gltf_nodes,
        "meshes": gltf_meshes,
        "materials": materials,
        "accessors": accessors,
        "bufferViews": buffer_views,
        "buffers": [{"byteLength": len(blob),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(blob)).decode("ascii")}],
    }
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    out = os.path.join(root, "assets", "default_scene.gltf")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    with open(out, "w", newline="\n") as f:
        json.dump(document, f, indent=1)
        f.write("\n")
    triangles = sum(len(m.indices) // 3 for _, m, _ in meshes)
    print("wrote %s: %d nodes, %d meshes, %d stored triangles" % (out, len(nodes), len(meshes), triangles))


if __name__ == "__main__":
    main()
