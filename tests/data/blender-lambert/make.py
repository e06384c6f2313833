"""Blender reference for illum's glTF import and path tracer: a Lambertian Cornell-like box lit
by one point, one spot and one sun light (KHR_lights_punctual), exported with Blender's own
glTF exporter and rendered with Cycles.

Run from anywhere with Blender as a Python module (bpy 5.3.1 on Python 3.13) and the `OpenEXR`
package (3.5.3):

    ~/.pyenv/versions/3.13.0/bin/python tests/data/blender-lambert/make.py

Writes next to this script:
  box.gltf + box.bin   Blender's glTF export (lights in the exporter's default "Standard" units)
  cycles.exr           mean of SEEDS independent Cycles renders, with the `variance` (per-sample,
                       R G B) and `samples` (N) layers of illum's statistical test
  cycles.json          settings and per-channel image means

The spot: glTF's falloff is t² with t = clamp((cos θ − cos outer)/(cos inner − cos outer), 0, 1);
Cycles' own spot blend is a different curve. The exporter writes outer = spot_size/2 and
inner = outer·(1 − spot_blend). After exporting, the render sets spot_blend = 0 (a hard edge at
the outer cone, where t² is already 0) and multiplies the spot's emission by t², computed in the
light's node tree from the emission direction in the light's own space (Texture Coordinate →
Normal; the spot shines along its local −Z, so cos θ = −N.z/|N|).
"""

import json
import math
import os
import sys

import bpy

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
import blender_cycles  # noqa: E402  (tests/data/blender_cycles.py)
SIZE = 64
SEEDS = int(os.environ.get("SEEDS", 16))
SPP = int(os.environ.get("SPP", 256))  # per seed
BOUNCES = 8  # Cycles bounces; illum's max_depth is BOUNCES + 2

SPOT_OUTER_DEG = 35.0
SPOT_BLEND = 0.4  # inner = 35° · 0.6 = 21°

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene


WHITE = blender_cycles.lambertian("white", (0.75, 0.75, 0.75))
RED = blender_cycles.lambertian("red", (0.7, 0.12, 0.1))
GREEN = blender_cycles.lambertian("green", (0.12, 0.6, 0.15))
BLOCK = blender_cycles.lambertian("block", (0.6, 0.55, 0.4))


def mesh_object(name, verts, faces, mat):
    me = bpy.data.meshes.new(name)
    me.from_pydata(verts, [], faces)
    me.update()
    me.materials.append(mat)
    ob = bpy.data.objects.new(name, me)
    scene.collection.objects.link(ob)
    return ob


# Blender is z-up; the box spans x, y in [-1, 1], z in [0, 2], open at y = -1 (the camera's
# side). Quads wind counter-clockwise seen from inside the box.
mesh_object("floor", [(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], [(0, 1, 2, 3)], WHITE)
mesh_object("ceiling", [(-1, -1, 2), (-1, 1, 2), (1, 1, 2), (1, -1, 2)], [(0, 1, 2, 3)], WHITE)
mesh_object("back", [(-1, 1, 0), (1, 1, 0), (1, 1, 2), (-1, 1, 2)], [(0, 1, 2, 3)], WHITE)
mesh_object("left", [(-1, -1, 0), (-1, 1, 0), (-1, 1, 2), (-1, -1, 2)], [(0, 1, 2, 3)], RED)
mesh_object("right", [(1, -1, 0), (1, -1, 2), (1, 1, 2), (1, 1, 0)], [(0, 1, 2, 3)], GREEN)


def block(name, cx, cy, half, height, angle_deg):
    a = math.radians(angle_deg)
    c, s = math.cos(a), math.sin(a)
    corners = [(-half, -half), (half, -half), (half, half), (-half, half)]
    ring = [(cx + c * x - s * y, cy + s * x + c * y) for x, y in corners]
    verts = [(x, y, 0.0) for x, y in ring] + [(x, y, height) for x, y in ring]
    faces = [(3, 2, 1, 0), (4, 5, 6, 7)] + [(i, (i + 1) % 4, 4 + (i + 1) % 4, 4 + i) for i in range(4)]
    return mesh_object(name, verts, faces, BLOCK)


block("tall", -0.35, 0.35, 0.3, 1.2, 20.0)
block("short", 0.4, -0.25, 0.28, 0.55, -18.0)




blender_cycles.light(scene, "point", "POINT", (0.45, 0.4, 1.75), (0, 0, 0), 12.0, (1.0, 0.92, 0.8))
spot = blender_cycles.light(scene, "spot", "SPOT", (-0.55, -0.3, 1.9), (25.0, -20.0, 0.0), 30.0, (0.8, 0.9, 1.0))
spot.data.spot_size = math.radians(2 * SPOT_OUTER_DEG)
spot.data.spot_blend = SPOT_BLEND
# The sun shines in through the open front, from above and behind the camera.
blender_cycles.light(scene, "sun", "SUN", (0, -3, 3), (55.0, 0.0, -15.0), 1.5, (1.0, 1.0, 0.95))

blender_cycles.camera(scene, (0.0, -3.7, 1.0), (90.0, 0.0, 0.0), SIZE)  # looking along +y

blender_cycles.export_gltf(os.path.join(HERE, "box.gltf"))

# --- Cycles render, with glTF's spot falloff in the spot's node tree ---
cos_out = math.cos(math.radians(SPOT_OUTER_DEG))
cos_in = math.cos(math.radians(SPOT_OUTER_DEG) * (1.0 - SPOT_BLEND))
spot.data.spot_blend = 0.0
spot.data.use_nodes = True
nt = spot.data.node_tree
emission = next(n for n in nt.nodes if n.type == "EMISSION")
coord = nt.nodes.new("ShaderNodeTexCoord")
norm = nt.nodes.new("ShaderNodeVectorMath")
norm.operation = "NORMALIZE"
nt.links.new(coord.outputs["Normal"], norm.inputs[0])
sep = nt.nodes.new("ShaderNodeSeparateXYZ")
nt.links.new(norm.outputs["Vector"], sep.inputs[0])
# t = clamp((−z − cos_out) / (cos_in − cos_out)) = clamp(z · a + b) with a = −1/(cos_in − cos_out)
t = nt.nodes.new("ShaderNodeMath")
t.operation = "MULTIPLY_ADD"
t.use_clamp = True
nt.links.new(sep.outputs["Z"], t.inputs[0])
t.inputs[1].default_value = -1.0 / (cos_in - cos_out)
t.inputs[2].default_value = -cos_out / (cos_in - cos_out)
t2 = nt.nodes.new("ShaderNodeMath")
t2.operation = "POWER"
nt.links.new(t.outputs["Value"], t2.inputs[0])
t2.inputs[1].default_value = 2.0
strength = nt.nodes.new("ShaderNodeMath")
strength.operation = "MULTIPLY"
nt.links.new(t2.outputs["Value"], strength.inputs[0])
strength.inputs[1].default_value = emission.inputs["Strength"].default_value
nt.links.new(strength.outputs["Value"], emission.inputs["Strength"])

info = blender_cycles.render_reference(
    scene,
    HERE,
    SIZE,
    SEEDS,
    SPP,
    BOUNCES,
    spot_outer_deg=SPOT_OUTER_DEG,
    spot_inner_deg=SPOT_OUTER_DEG * (1.0 - SPOT_BLEND),
)
print(json.dumps(info, indent=2))
