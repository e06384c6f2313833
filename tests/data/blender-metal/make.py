"""Builds the metal-spheres reference of tests/data/blender-metal with Blender as a module.

Run: ~/.pyenv/versions/3.13.0/bin/python tests/data/blender-metal/make.py [samples]
(bpy 5.3.1 from PyPI). Writes metals.gltf + metals.bin (Blender's own glTF exporter) and
cycles.exr (Cycles, CPU, single-scattering GGX, half-float RGB) next to this script.

The scene: a box open towards the camera (walls: Principled BSDF, metallic 0, roughness 1),
lit only by an emissive quad under its ceiling (no lamps, so no candela conversion is involved),
with three spheres of glTF metal/roughness materials. Every Principled BSDF uses the
single-scattering `GGX` distribution, as glTF's specification does.
"""

import math
import os
import sys

import bpy

HERE = os.path.dirname(os.path.abspath(__file__))
SAMPLES = int(sys.argv[1]) if len(sys.argv) > 1 else 1024
WIDTH, HEIGHT = 128, 96

# name, base colour, metallic, roughness, centre x (Blender: z up, camera looks along +y)
SPHERES = [
    ("gold", (1.0, 0.766, 0.336), 0.9, 0.3, -0.66),
    ("silver", (0.95, 0.93, 0.88), 1.0, 0.55, 0.0),
    ("copper", (0.955, 0.638, 0.538), 1.0, 0.15, 0.66),
]
RADIUS = 0.3
SPHERE_Y = 0.1
LIGHT_STRENGTH = 8.0

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene


def principled(name, base, metallic, roughness, emission=None):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    p = m.node_tree.nodes["Principled BSDF"]
    p.distribution = "GGX"
    p.inputs["Base Color"].default_value = (*base, 1.0)
    p.inputs["Metallic"].default_value = metallic
    p.inputs["Roughness"].default_value = roughness
    if emission is not None:
        p.inputs["Emission Color"].default_value = (1.0, 1.0, 1.0, 1.0)
        p.inputs["Emission Strength"].default_value = emission
    return m


def quad(name, verts, material):
    """One quad, its vertices counter-clockwise seen from the side it faces."""
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts, [], [(0, 1, 2, 3)])
    mesh.materials.append(material)
    obj = bpy.data.objects.new(name, mesh)
    scene.collection.objects.link(obj)
    return obj


white = principled("white", (0.6, 0.6, 0.6), 0.0, 1.0)
red = principled("red", (0.6, 0.08, 0.06), 0.0, 1.0)
green = principled("green", (0.1, 0.5, 0.12), 0.0, 1.0)
lamp = principled("lamp", (0.0, 0.0, 0.0), 0.0, 1.0, emission=LIGHT_STRENGTH)

quad("floor", [(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], white)
quad("ceiling", [(-1, -1, 2), (-1, 1, 2), (1, 1, 2), (1, -1, 2)], white)
quad("back", [(-1, 1, 0), (1, 1, 0), (1, 1, 2), (-1, 1, 2)], white)
quad("left", [(-1, -1, 0), (-1, 1, 0), (-1, 1, 2), (-1, -1, 2)], red)
quad("right", [(1, -1, 0), (1, -1, 2), (1, 1, 2), (1, 1, 0)], green)
h = 0.4
quad("light", [(-h, -h, 1.99), (-h, h, 1.99), (h, h, 1.99), (h, -h, 1.99)], lamp)

for name, base, metallic, roughness, x in SPHERES:
    bpy.ops.mesh.primitive_uv_sphere_add(
        segments=48, ring_count=24, radius=RADIUS, location=(x, SPHERE_Y, RADIUS)
    )
    obj = bpy.context.active_object
    obj.name = name
    bpy.ops.object.shade_smooth()
    obj.data.materials.append(principled(name, base, metallic, roughness))

cam_data = bpy.data.cameras.new("camera")
cam_data.sensor_fit = "HORIZONTAL"
cam_data.angle = math.radians(46.0)
cam = bpy.data.objects.new("camera", cam_data)
cam.location = (0.0, -2.4, 0.75)
cam.rotation_euler = (math.radians(84.0), 0.0, 0.0)
scene.collection.objects.link(cam)
scene.camera = cam

world = bpy.data.worlds.new("black")
world.use_nodes = True
world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
scene.world = world

r = scene.render
r.engine = "CYCLES"
r.resolution_x, r.resolution_y, r.resolution_percentage = WIDTH, HEIGHT, 100
r.film_transparent = False
c = scene.cycles
c.device = "CPU"
c.samples = SAMPLES
c.use_adaptive_sampling = False
c.use_denoising = False
c.seed = 1
c.pixel_filter_type = "BOX"
c.filter_width = 1.0
c.max_bounces = c.diffuse_bounces = c.glossy_bounces = 32
c.transmission_bounces = c.volume_bounces = 0
c.transparent_max_bounces = 8
c.blur_glossy = 0.0
c.sample_clamp_direct = c.sample_clamp_indirect = 0.0
c.light_sampling_threshold = 0.0
c.caustics_reflective = c.caustics_refractive = True
scene.view_settings.view_transform = "Standard"
scene.view_settings.look = "None"
scene.view_settings.exposure = 0.0
scene.view_settings.gamma = 1.0

bpy.ops.export_scene.gltf(
    filepath=os.path.join(HERE, "metals.gltf"),
    export_format="GLTF_SEPARATE",
    export_cameras=True,
    export_lights=False,
    export_yup=True,
    export_apply=True,
    export_texcoords=False,
)

s = r.image_settings
s.file_format = "OPEN_EXR"
s.color_mode = "RGB"
s.color_depth = "16"
s.exr_codec = "ZIP"
r.filepath = os.path.join(HERE, "cycles.exr")
bpy.ops.render.render(write_still=True)
print("wrote", r.filepath, bpy.app.version_string, SAMPLES, "spp")
