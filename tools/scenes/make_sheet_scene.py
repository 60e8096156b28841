#!/usr/bin/env python3
"""Writes scenes/sheet_wall.gltf: a semi-transparent thin sheet 1 m in front of the camera and a
diffuse wall 3 m away (the two-return mixed pixel of thesis ch. 3 and 5).

    python3 tools/scenes/make_sheet_scene.py [--out DIR]     # default DIR: <repo>/scenes

Geometry (metres, glTF axes, camera at the origin looking along -Z, no tof_emitter light: the
renderer's camera emitter is co-located with the lens):
  sheet  4 x 4 m quad at z = -1, grey 0.5, KHR_materials_transmission factor 0.8, ior 1.5
         (thin-walled: no KHR_materials_volume). Its own return comes from the 20 % diffuse part.
  wall   8 x 8 m Lambertian quad at z = -3, grey 0.7.
  camera yfov 40 deg, aspect 4:3.
At normal incidence the discrete returns are at 1 m (a = 0.2 * 0.5 / pi per W/sr) and 3 m
(a = (0.8 * (1 - 2R/(1+R)) * 0.5)^2 * 0.7 / pi / 9, R = 0.04). Byte-identical on every run.
Uses the shared writer gltf_writer.py (same folder).
"""

import math
import os
import sys

sys.dont_write_bytecode = True  # leave no __pycache__ in tools/
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from gltf_writer import Gltf, generator_main, quad  # noqa: E402


def make_sheet_wall(path):
    g = Gltf("Thin semi-transparent sheet (t = 0.8, n = 1.5) at 1 m before a diffuse wall at 3 m.",
             generator="tools/scenes/make_sheet_scene.py")
    sheet = g.material("sheet", [0.5, 0.5, 0.5], 0.0, 1.0, extensions={
        "KHR_materials_transmission": {"transmissionFactor": 0.8},
        "KHR_materials_ior": {"ior": 1.5},
    }, double_sided=True)
    wall = g.material("wall", [0.7, 0.7, 0.7], 0.0, 1.0)
    ms = g.mesh("sheet", quad([-2, -2, -1], [2, -2, -1], [2, 2, -1], [-2, 2, -1]), sheet)
    mw = g.mesh("wall", quad([-4, -4, -3], [4, -4, -3], [4, 4, -3], [-4, 4, -3]), wall)
    g.node({"name": "sheet", "mesh": ms})
    g.node({"name": "wall", "mesh": mw})
    cam = g.camera("camera", math.radians(40), 4.0 / 3.0)
    g.node({"name": "camera", "camera": cam, "translation": [0, 0, 0]})
    g.write(path)


def main():
    generator_main(__doc__, (("sheet_wall.gltf", make_sheet_wall),))


if __name__ == "__main__":
    main()
