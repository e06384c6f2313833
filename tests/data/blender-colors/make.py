"""Blender reference for illum's glTF COLOR_0 (vertex colours) in the path tracer: a floor whose
five vertices (four corners and the centre) carry distinct float colours, a cube whose eight
corners carry distinct byte colours, both materials' Base Color taken from the colour attribute,
a white back wall, one point light and one sun, exported with Blender's own glTF exporter and
rendered with Cycles with the settings of tests/data/blender-lambert
(tests/data/blender_cycles.py).

Run from anywhere with Blender as a Python module (bpy 5.3.1 on Python 3.13) and the `OpenEXR`
package (3.5.3):

    ~/.pyenv/versions/3.13.0/bin/python tests/data/blender-colors/make.py

(EXPORT_ONLY=1 writes the glTF and stops before rendering.)

Writes next to this script:
  colors.gltf + colors.bin   Blender's glTF export
  cycles.exr     mean of SEEDS independent Cycles renders, with the `variance` (per-sample,
                 R G B) and `samples` (N) layers of illum's statistical test
  cycles.json    settings and per-channel image means

Both meshes are built from triangles, so Cycles and the exporter cannot pick different diagonals
of a quad (the colours are interpolated across each triangle, and a quad's two triangulations
interpolate differently). The floor's attribute is FLOAT_COLOR (linear floats), the cube's
BYTE_COLOR (Blender stores its bytes sRGB-encoded and both Cycles and the exporter decode them
to linear), so the file tests both kinds of Blender colour attribute. The colour is the Base
Color itself (a Color Attribute node linked straight into it, factor 1), which the exporter
writes as COLOR_0 with baseColorFactor 1.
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
ATTRIBUTE = "Col"

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene


def coloured(name):
    """Lambertian, its base colour the mesh's colour attribute `ATTRIBUTE`."""
    m = blender_cycles.lambertian(name, (1.0, 1.0, 1.0))
    bsdf = m.node_tree.nodes["Principled BSDF"]
    attr = m.node_tree.nodes.new("ShaderNodeVertexColor")
    attr.layer_name = ATTRIBUTE
    m.node_tree.links.new(attr.outputs["Color"], bsdf.inputs["Base Color"])
    return m


COLOURED = coloured("coloured")
WHITE = blender_cycles.lambertian("white", (0.75, 0.75, 0.75))


def mesh_object(name, verts, triangles, mat, colours=None, kind="FLOAT_COLOR"):
    """A triangle mesh; `colours[i]` (linear RGB) for vertex i as a POINT attribute of `kind`."""
    me = bpy.data.meshes.new(name)
    me.from_pydata(verts, [], triangles)
    me.update()
    if colours is not None:
        attr = me.color_attributes.new(ATTRIBUTE, kind, "POINT")
        for i, rgb in enumerate(colours):
            attr.data[i].color = (*rgb, 1.0)  # linear; a BYTE_COLOR stores it sRGB-encoded
        me.color_attributes.active_color = attr
    me.materials.append(mat)
    ob = bpy.data.objects.new(name, me)
    scene.collection.objects.link(ob)
    return ob


# Blender is z-up; the floor spans x, y in [-1.5, 1.5], the back wall stands at y = 1.5, the
# camera looks along +y from y = -4.
mesh_object(
    "floor",
    [(-1.5, -1.5, 0), (1.5, -1.5, 0), (1.5, 1.5, 0), (-1.5, 1.5, 0), (0, 0, 0)],
    [(0, 1, 4), (1, 2, 4), (2, 3, 4), (3, 0, 4)],
    COLOURED,
    [(0.8, 0.1, 0.1), (0.1, 0.7, 0.15), (0.15, 0.2, 0.85), (0.85, 0.75, 0.1), (0.7, 0.7, 0.7)],
    "FLOAT_COLOR",
)
mesh_object(
    "back",
    [(-1.5, 1.5, 0), (1.5, 1.5, 0), (1.5, 1.5, 2.5), (-1.5, 1.5, 2.5)],
    [(0, 1, 2), (0, 2, 3)],
    WHITE,
)


def cube(name, cx, cy, half, angle_deg, colours):
    """A cube standing on the floor, 12 triangles, one colour per corner."""
    a = math.radians(angle_deg)
    c, s = math.cos(a), math.sin(a)
    corners = [(-half, -half), (half, -half), (half, half), (-half, half)]
    ring = [(cx + c * x - s * y, cy + s * x + c * y) for x, y in corners]
    verts = [(x, y, 0.0) for x, y in ring] + [(x, y, 2 * half) for x, y in ring]
    quads = [(3, 2, 1, 0), (4, 5, 6, 7)] + [(i, (i + 1) % 4, 4 + (i + 1) % 4, 4 + i) for i in range(4)]
    triangles = [t for a, b, c_, d in quads for t in ((a, b, c_), (a, c_, d))]
    return mesh_object(name, verts, triangles, COLOURED, colours, "BYTE_COLOR")


cube(
    "cube",
    0.25,
    0.2,
    0.5,
    30.0,
    [
        (0.9, 0.05, 0.05),
        (0.05, 0.9, 0.05),
        (0.05, 0.05, 0.9),
        (0.9, 0.9, 0.05),
        (0.05, 0.9, 0.9),
        (0.9, 0.05, 0.9),
        (0.9, 0.9, 0.9),
        (0.3, 0.15, 0.05),
    ],
)

blender_cycles.light(scene, "point", "POINT", (-0.9, -0.6, 1.8), (0, 0, 0), 40.0, (1.0, 0.95, 0.85))
blender_cycles.light(scene, "sun", "SUN", (0, -3, 3), (50.0, 0.0, 35.0), 1.2, (0.9, 0.95, 1.0))

blender_cycles.camera(scene, (0.0, -4.0, 2.0), (70.0, 0.0, 0.0), SIZE)  # looking along +y, 20° down

blender_cycles.export_gltf(os.path.join(HERE, "colors.gltf"))
if os.environ.get("EXPORT_ONLY"):
    sys.exit(0)

info = blender_cycles.render_reference(scene, HERE, SIZE, SEEDS, SPP, BOUNCES)
print(json.dumps(info, indent=2))
