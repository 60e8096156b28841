#!/usr/bin/env python3
"""Writes the shipped glTF 2.0 scenes into scenes/ (deterministic; Python standard library only).

    python3 tools/scenes/make_scenes.py [--out DIR]     # default DIR: <repo>/scenes

Scenes (units: metres; glTF axes: +Y up, right-handed; cameras look along their local -Z).
Every file embeds its buffer as a base64 data URI. See docs/scenes.md for the description.

  default.gltf     floor + two walls meeting in a corner ~3.6 m from the camera, a box and a
                   glossy metal sphere on the floor; perspective camera.
  plane.gltf       4 x 4 m Lambertian plane (z = 0, facing +Z), camera at (0, 0, 2) looking -Z.
  corner.gltf      two perpendicular 2 x 2 m Lambertian walls, camera on the bisector.
  box_closed.gltf  closed 2 x 2 x 2 m Lambertian box with inward-facing faces, camera inside.

Running it twice gives byte-identical files (fixed geometry, fixed float formatting).
"""

import argparse
import base64
import json
import math
import os
import struct

# ---------------------------------------------------------------------------------------------
# Geometry: each mesh is (positions, normals, indices) with flat per-face normals.


def quad(p0, p1, p2, p3):
    """Planar quad p0..p3, counter-clockwise seen from its front; normal from the winding."""
    u = [p1[i] - p0[i] for i in range(3)]
    v = [p3[i] - p0[i] for i in range(3)]
    n = normalize(cross(u, v))
    return [p0, p1, p2, p3], [n] * 4, [0, 1, 2, 0, 2, 3]


def merge(*meshes):
    pos, nrm, idx = [], [], []
    for p, n, i in meshes:
        base = len(pos)
        pos += p
        nrm += n
        idx += [base + k for k in i]
    return pos, nrm, idx


def box(hx, hy, hz, inward=False):
    """Axis-aligned box centred at the origin, half extents (hx, hy, hz); 6 faces x 4 vertices."""
    faces = []
    c = [[sx * hx, sy * hy, sz * hz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
    # c index = 4*(sx>0) + 2*(sy>0) + (sz>0); faces listed counter-clockwise seen from outside.
    outward = [
        (c[4], c[6], c[7], c[5]),  # +X
        (c[0], c[1], c[3], c[2]),  # -X
        (c[2], c[3], c[7], c[6]),  # +Y
        (c[0], c[4], c[5], c[1]),  # -Y
        (c[1], c[5], c[7], c[3]),  # +Z
        (c[0], c[2], c[6], c[4]),  # -Z
    ]
    for f in outward:
        faces.append(quad(*(f[::-1] if inward else f)))
    return merge(*faces)


def uv_sphere(r, seg, rings):
    """UV sphere of radius r with smooth (analytic) normals."""
    pos, nrm, idx = [], [], []
    for j in range(rings + 1):
        th = math.pi * j / rings
        for i in range(seg + 1):
            ph = 2 * math.pi * i / seg
            n = [math.sin(th) * math.cos(ph), math.cos(th), -math.sin(th) * math.sin(ph)]
            pos.append([r * x for x in n])
            nrm.append(n)
    for j in range(rings):
        for i in range(seg):
            a = j * (seg + 1) + i
            b = a + seg + 1
            if j != 0:
                idx += [a, b, a + 1]
            if j != rings - 1:
                idx += [a + 1, b, b + 1]
    return pos, nrm, idx


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def normalize(v):
    length = math.sqrt(sum(x * x for x in v))
    return [x / length for x in v]


def quat_axis_angle(axis, angle):
    """glTF quaternion (x, y, z, w) for a rotation by `angle` about unit `axis`."""
    s = math.sin(angle / 2)
    return [axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2)]


def quat_look(direction):
    """Rotation taking the camera's -Z to `direction`, keeping the camera's +X horizontal
    (yaw about +Y, then pitch about the camera's X): q = q_yaw * q_pitch."""
    d = normalize(direction)
    yaw = math.atan2(-d[0], -d[2])
    pitch = math.asin(max(-1.0, min(1.0, d[1])))
    qy = quat_axis_angle([0, 1, 0], yaw)
    qx = quat_axis_angle([1, 0, 0], pitch)
    x1, y1, z1, w1 = qy
    x2, y2, z2, w2 = qx
    return [w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2]


# ---------------------------------------------------------------------------------------------
# glTF writer


def num(x):
    """Fixed formatting: 9 significant digits (float32 precision), no '-0'."""
    v = float("%.9g" % x)
    if v == 0:
        v = 0.0
    return int(v) if v == int(v) and abs(v) < 1e9 else v


class Gltf:
    def __init__(self, generator_note):
        self.doc = {
            "asset": {"version": "2.0", "generator": "tools/scenes/make_scenes.py",
                      "extras": {"description": generator_note}},
            "scene": 0,
            "scenes": [{"nodes": []}],
            "nodes": [], "meshes": [], "materials": [], "accessors": [], "bufferViews": [],
        }
        self.bin = bytearray()

    def _view(self, data, target):
        while len(self.bin) % 4:
            self.bin.append(0)
        off = len(self.bin)
        self.bin += data
        self.doc["bufferViews"].append(
            {"buffer": 0, "byteOffset": off, "byteLength": len(data), "target": target})
        return len(self.doc["bufferViews"]) - 1

    def _vec3(self, values, with_bounds):
        f32 = [[struct.unpack("<f", struct.pack("<f", c))[0] for c in v] for v in values]
        data = b"".join(struct.pack("<3f", *v) for v in f32)
        acc = {"bufferView": self._view(data, 34962), "componentType": 5126,
               "count": len(values), "type": "VEC3"}
        if with_bounds:
            acc["min"] = [num(min(v[i] for v in f32)) for i in range(3)]
            acc["max"] = [num(max(v[i] for v in f32)) for i in range(3)]
        self.doc["accessors"].append(acc)
        return len(self.doc["accessors"]) - 1

    def material(self, name, color, metallic=0.0, roughness=1.0):
        self.doc["materials"].append({
            "name": name,
            "pbrMetallicRoughness": {"baseColorFactor": [num(c) for c in color] + [1],
                                     "metallicFactor": num(metallic),
                                     "roughnessFactor": num(roughness)}})
        return len(self.doc["materials"]) - 1

    def mesh(self, name, geometry, material):
        pos, nrm, idx = geometry
        p = self._vec3(pos, True)
        n = self._vec3(nrm, False)
        assert max(idx) < 65536
        ia = {"bufferView": self._view(struct.pack("<%dH" % len(idx), *idx), 34963),
              "componentType": 5123, "count": len(idx), "type": "SCALAR"}
        self.doc["accessors"].append(ia)
        self.doc["meshes"].append({"name": name, "primitives": [
            {"attributes": {"POSITION": p, "NORMAL": n},
             "indices": len(self.doc["accessors"]) - 1, "material": material}]})
        return len(self.doc["meshes"]) - 1

    def node(self, node, root=True):
        for key in ("translation", "rotation", "scale"):
            if key in node:
                node[key] = [num(x) for x in node[key]]
        self.doc["nodes"].append(node)
        i = len(self.doc["nodes"]) - 1
        if root:
            self.doc["scenes"][0]["nodes"].append(i)
        return i

    def camera(self, name, yfov, aspect, znear=0.05, zfar=100.0):
        self.doc.setdefault("cameras", []).append({
            "name": name, "type": "perspective",
            "perspective": {"yfov": num(yfov), "aspectRatio": num(aspect),
                            "znear": num(znear), "zfar": num(zfar)}})
        return len(self.doc["cameras"]) - 1

    def write(self, path):
        while len(self.bin) % 4:
            self.bin.append(0)
        self.doc["buffers"] = [{
            "byteLength": len(self.bin),
            "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(self.bin)).decode()}]
        tmp = path + ".tmp"
        with open(tmp, "w", encoding="ascii", newline="\n") as f:
            json.dump(self.doc, f, indent=1)
            f.write("\n")
        os.replace(tmp, path)


# ---------------------------------------------------------------------------------------------
# Scenes

def make_default(path):
    g = Gltf("Indoor multipath corner: floor, back and left wall, a box and a metal sphere.")
    floor = g.material("floor_grey", [0.5, 0.5, 0.5])
    back = g.material("wall_white", [0.8, 0.8, 0.8])
    left = g.material("wall_terracotta", [0.7, 0.3, 0.2])
    blue = g.material("box_blue", [0.2, 0.4, 0.7])
    metal = g.material("sphere_metal", [0.9, 0.9, 0.9], metallic=1.0, roughness=0.4)
    # Room: floor y = 0 over x in [-1.5, 2.5], z in [-3, 1]; back wall z = -3; left wall x = -1.5;
    # walls 2.5 m high. The corner line is x = -1.5, z = -3. Box and sphere rest 1 mm above the
    # floor so that no two surfaces are coplanar or touch.
    x0, x1, z0, z1, h = -1.5, 2.5, -3.0, 1.0, 2.5
    m_floor = g.mesh("floor", quad([x0, 0, z1], [x1, 0, z1], [x1, 0, z0], [x0, 0, z0]), floor)
    m_back = g.mesh("back_wall", quad([x0, 0, z0], [x1, 0, z0], [x1, h, z0], [x0, h, z0]), back)
    m_left = g.mesh("left_wall", quad([x0, 0, z1], [x0, 0, z0], [x0, h, z0], [x0, h, z1]), left)
    children = [g.node({"name": n, "mesh": m}, root=False)
                for n, m in (("floor", m_floor), ("back_wall", m_back), ("left_wall", m_left))]
    g.node({"name": "room", "children": children})
    m_box = g.mesh("box", box(0.3, 0.3, 0.3), blue)
    g.node({"name": "box", "mesh": m_box, "translation": [0.3, 0.301, -2.0],
            "rotation": quat_axis_angle([0, 1, 0], math.radians(30))})
    m_sph = g.mesh("sphere", uv_sphere(0.3, 24, 16), metal)
    g.node({"name": "sphere", "mesh": m_sph, "translation": [-0.7, 0.301, -1.9]})
    cam_pos = [0.5, 1.4, 0.0]
    target = [-0.4, 0.6, -2.6]
    cam = g.camera("camera", math.radians(60), 4.0 / 3.0)
    g.node({"name": "camera", "camera": cam, "translation": cam_pos,
            "rotation": quat_look([target[i] - cam_pos[i] for i in range(3)])})
    g.write(path)


def make_plane(path):
    g = Gltf("4 x 4 m Lambertian plane at z = 0 facing +Z; camera at (0, 0, 2) looking -Z.")
    mat = g.material("lambert_grey", [0.5, 0.5, 0.5])
    m = g.mesh("plane", quad([-2, -2, 0], [2, -2, 0], [2, 2, 0], [-2, 2, 0]), mat)
    g.node({"name": "plane", "mesh": m})
    cam = g.camera("camera", math.radians(60), 1.0)
    g.node({"name": "camera", "camera": cam, "translation": [0, 0, 2]})
    g.write(path)


def make_corner(path):
    g = Gltf("Two perpendicular 2 x 2 m Lambertian walls meeting along the y axis; "
             "camera on the bisector x = z looking at the corner.")
    mat = g.material("lambert_light_grey", [0.7, 0.7, 0.7])
    # Wall A: z = 0, x in [0, 2], facing +Z. Wall B: x = 0, z in [0, 2], facing +X.
    ma = g.mesh("wall_a", quad([0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0]), mat)
    mb = g.mesh("wall_b", quad([0, 0, 2], [0, 0, 0], [0, 2, 0], [0, 2, 2]), mat)
    g.node({"name": "wall_a", "mesh": ma})
    g.node({"name": "wall_b", "mesh": mb})
    cam = g.camera("camera", math.radians(50), 1.0)
    # At (1.8, 1, 1.8): 2.55 m from the corner line, looking along (-1, 0, -1)/sqrt(2).
    g.node({"name": "camera", "camera": cam, "translation": [1.8, 1.0, 1.8],
            "rotation": quat_axis_angle([0, 1, 0], math.radians(45))})
    g.write(path)


def make_box_closed(path):
    g = Gltf("Closed 2 x 2 x 2 m Lambertian box (x, z in [-1, 1], y in [0, 2]) with "
             "inward-facing faces; camera at its centre looking -Z.")
    mat = g.material("lambert_grey", [0.5, 0.5, 0.5])
    m = g.mesh("box_inside", box(1.0, 1.0, 1.0, inward=True), mat)
    g.node({"name": "box", "mesh": m, "translation": [0, 1, 0]})
    cam = g.camera("camera", math.radians(60), 1.0, znear=0.01)
    g.node({"name": "camera", "camera": cam, "translation": [0, 1, 0]})
    g.write(path)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.normpath(os.path.join(here, "..", "..", "scenes")))
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    for name, fn in (("default.gltf", make_default), ("plane.gltf", make_plane),
                     ("corner.gltf", make_corner), ("box_closed.gltf", make_box_closed)):
        fn(os.path.join(args.out, name))
        print(os.path.join(args.out, name))


if __name__ == "__main__":
    main()
