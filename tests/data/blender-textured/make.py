"""Blender reference for illum's glTF textures in the path tracer: a checkerboard floor and a
checkerboard cube (glTF baseColorTexture, nearest filtering), a white back wall, one point
light and one sun, exported with Blender's own glTF exporter and rendered with Cycles with the
settings of tests/data/blender-lambert (see its make.py).

Run from anywhere with Blender as a Python module (bpy 5.3.1 on Python 3.13) and the `OpenEXR`
package (3.5.3):

    ~/.pyenv/versions/3.13.0/bin/python tests/data/blender-textured/make.py

Writes next to this script:
  textured.gltf + textured.bin + checker.png   Blender's glTF export (the image it copies)
  cycles.exr     mean of SEEDS independent Cycles renders, with the `variance` (per-sample,
                 R G B) and `samples` (N) layers of illum's statistical test
  cycles.json    settings and per-channel image means

The texture is scenes/assets/checker.png (64 × 64, 8-pixel squares, made by
scripts/assets/npm_meshes.py), read with Blender's "Closest" interpolation, which the exporter
writes as a NEAREST sampler: Cycles and illum then look up the same texel at a hit, with no
question of how either interpolates or filters. 8-pixel squares stay pure in mip levels 1 to 3,
should illum's ray cones pick one: a square is at least about 3 image pixels wide or tall in
the render, so a texel is at least ⅜ of a pixel and the level stays within those.
"""

import json
import math
import os
import sys

import bpy

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
import blender_cycles  # noqa: E402  (tests/data/blender_cycles.py)

CHECKER = os.path.join(HERE, "..", "..", "..", "scenes", "assets", "checker.png")
SIZE = 64
SEEDS = int(os.environ.get("SEEDS", 16))
SPP = int(os.environ.get("SPP", 256))  # per seed
BOUNCES = 8  # Cycles bounces; illum's max_depth is BOUNCES + 2

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
image = bpy.data.images.load(os.path.abspath(CHECKER))
image.colorspace_settings.name = "sRGB"


def checked(name):
    """Lambertian, its base colour the checkerboard with Closest (nearest) lookups."""
    m = blender_cycles.lambertian(name, (1.0, 1.0, 1.0))
    bsdf = m.node_tree.nodes["Principled BSDF"]
    tex = m.node_tree.nodes.new("ShaderNodeTexImage")
    tex.image = image
    tex.interpolation = "Closest"
    tex.extension = "REPEAT"
    m.node_tree.links.new(tex.outputs["Color"], bsdf.inputs["Base Color"])
    return m


CHECKED = checked("checked")
WHITE = blender_cycles.lambertian("white", (0.75, 0.75, 0.75))


def mesh_object(name, verts, faces, uvs, mat):
    """A mesh with one uv per face corner (`uvs[f][k]` for corner k of face f)."""
    me = bpy.data.meshes.new(name)
    me.from_pydata(verts, [], faces)
    me.update()
    layer = me.uv_layers.new(name="UVMap")
    loop = 0
    for f, face in enumerate(faces):
        for k in range(len(face)):
            layer.data[loop].uv = uvs[f][k]
            loop += 1
    me.materials.append(mat)
    ob = bpy.data.objects.new(name, me)
    scene.collection.objects.link(ob)
    return ob


QUAD_UV = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]

# Blender is z-up; the floor spans x, y in [-1.5, 1.5] with the checkerboard once (uv 0..1), the
# back wall stands at y = 1.5, the camera looks along +y from y = -4.
mesh_object(
    "floor",
    [(-1.5, -1.5, 0), (1.5, -1.5, 0), (1.5, 1.5, 0), (-1.5, 1.5, 0)],
    [(0, 1, 2, 3)],
    [QUAD_UV],
    CHECKED,
)
mesh_object(
    "back",
    [(-1.5, 1.5, 0), (1.5, 1.5, 0), (1.5, 1.5, 2.5), (-1.5, 1.5, 2.5)],
    [(0, 1, 2, 3)],
    [QUAD_UV],
    WHITE,
)


def cube(name, cx, cy, half, angle_deg):
    """A cube standing on the floor, each face a quarter of the checkerboard (uv 0..0.5)."""
    a = math.radians(angle_deg)
    c, s = math.cos(a), math.sin(a)
    corners = [(-half, -half), (half, -half), (half, half), (-half, half)]
    ring = [(cx + c * x - s * y, cy + s * x + c * y) for x, y in corners]
    verts = [(x, y, 0.0) for x, y in ring] + [(x, y, 2 * half) for x, y in ring]
    faces = [(3, 2, 1, 0), (4, 5, 6, 7)] + [(i, (i + 1) % 4, 4 + (i + 1) % 4, 4 + i) for i in range(4)]
    half_uv = [(u / 2, v / 2) for u, v in QUAD_UV]
    return mesh_object(name, verts, faces, [half_uv] * len(faces), CHECKED)


cube("cube", 0.25, 0.2, 0.5, 30.0)




blender_cycles.light(scene, "point", "POINT", (-0.9, -0.6, 1.8), (0, 0, 0), 40.0, (1.0, 0.95, 0.85))
blender_cycles.light(scene, "sun", "SUN", (0, -3, 3), (50.0, 0.0, 35.0), 1.2, (0.9, 0.95, 1.0))

blender_cycles.camera(scene, (0.0, -4.0, 2.0), (70.0, 0.0, 0.0), SIZE)  # looking along +y, 20° down

blender_cycles.export_gltf(os.path.join(HERE, "textured.gltf"))

info = blender_cycles.render_reference(scene, HERE, SIZE, SEEDS, SPP, BOUNCES)
print(json.dumps(info, indent=2))
