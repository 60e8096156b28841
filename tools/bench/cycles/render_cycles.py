"""Renders a glTF scene with Blender's Cycles (CPU) for the noise comparison of
tools/bench/cycles/compare.sh, and writes the image as a float32 .npy (H, W, 3) plus the render
time. Run by Blender, not by Python:

    blender -b --factory-startup --python tools/bench/cycles/render_cycles.py -- \
        SCENE.gltf OUT.npy SPP WIDTH HEIGHT THREADS SEED MAX_BOUNCES

The settings make Cycles estimate what `tof render --brdf lambertian` estimates: every material
is replaced by a Diffuse BSDF of its glTF base colour, the glTF point light keeps radius 0, no
world light, a 1-pixel box filter, no adaptive sampling, no denoising, no clamping, and
MAX_BOUNCES - 1 bounces (Cycles counts bounces after the first hit, tof counts scattering
events). The camera keeps the file's vertical field of view over the output's aspect, as tof
does (docs/conventions.md). Cycles' light threshold is 0: the scene's 1 W/sr light is dim enough in
Blender's units that the default threshold (0.01) would drop its samples at random.
"""
import sys
import time

import bpy
import numpy as np

# Debian 12's glTF importer (Blender 3.4) still uses np.bool, which numpy 1.24 removed.
if "bool" not in np.__dict__:
    np.bool = bool

argv = sys.argv[sys.argv.index("--") + 1:]
scene_path, out_npy = argv[0], argv[1]
spp, width, height, threads, seed, max_bounces = (int(v) for v in argv[2:8])

bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=scene_path)
sc = bpy.context.scene
sc.render.engine = "CYCLES"
cy = sc.cycles
cy.device = "CPU"
cy.samples = spp
cy.use_adaptive_sampling = False
cy.use_denoising = False
cy.seed = seed
cy.max_bounces = max_bounces - 1
cy.diffuse_bounces = max_bounces - 1
cy.glossy_bounces = 0
cy.transmission_bounces = 0
cy.transparent_max_bounces = 0
cy.light_sampling_threshold = 0.0  # else dim lights are skipped at random (binary pixels)
cy.sample_clamp_direct = 0.0
cy.sample_clamp_indirect = 0.0
cy.caustics_reflective = False
cy.caustics_refractive = False
cy.pixel_filter_type = "BOX"
cy.filter_width = 1.0
sc.render.threads_mode = "FIXED"
sc.render.threads = threads
sc.render.resolution_x = width
sc.render.resolution_y = height
sc.render.resolution_percentage = 100
sc.render.film_transparent = False
sc.world = None  # no environment light
sc.render.dither_intensity = 0.0
sc.view_settings.view_transform = "Standard"

for obj in sc.objects:
    if obj.type == "LIGHT":
        obj.data.shadow_soft_size = 0.0
    if obj.type == "CAMERA":
        sc.camera = obj
        yfov = obj.data.angle_y
        obj.data.sensor_fit = "VERTICAL"
        obj.data.angle_y = yfov

for mat in bpy.data.materials:
    if not mat.use_nodes:
        continue
    nodes = mat.node_tree.nodes
    base = (0.8, 0.8, 0.8, 1.0)
    for n in nodes:
        if n.type == "BSDF_PRINCIPLED":
            base = tuple(n.inputs["Base Color"].default_value)
    nodes.clear()
    diffuse = nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = base
    out = nodes.new("ShaderNodeOutputMaterial")
    mat.node_tree.links.new(diffuse.outputs["BSDF"], out.inputs["Surface"])

exr = out_npy[:-4] + ".exr"
sc.render.image_settings.file_format = "OPEN_EXR"
sc.render.image_settings.color_depth = "32"
sc.render.filepath = exr
t0 = time.perf_counter()
bpy.ops.render.render(write_still=True)
seconds = time.perf_counter() - t0
img = bpy.data.images.load(exr)
px = np.array(img.pixels[:], dtype=np.float32).reshape(height, width, img.channels)[::-1, :, :3]
np.save(out_npy, np.ascontiguousarray(px))
print(f"cycles: {spp} spp {width}x{height} {threads} threads: {seconds:.3f} s render")
with open(out_npy[:-4] + ".seconds", "w") as f:
    f.write(f"{seconds:.6f}\n")
