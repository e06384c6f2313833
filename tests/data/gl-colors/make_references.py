#!/usr/bin/env python3
"""Renders the vertex-colour OpenGL references in this folder with Mesa's real fixed-function
pipeline (OSMesa + PyOpenGL, no shaders: glColorMaterial, glColor4f per vertex, glBegin) and
writes, per scene, what illum needs to draw the same thing: `scene.toml` (the camera as the
matrices GL used, read back; lights in eye space; `color_material`), `mesh.obj` (`v x y z r g b`,
`vn`, `f a//a ...`: the float32 values GL drew) and `render.png` (GL's 8-bit RGB output, row 0
at the top, no gamma).

Run from anywhere: `PYOPENGL_PLATFORM=osmesa python3 make_references.py` (Debian: libosmesa6,
python3-opengl, python3-numpy); with `--probe` it prints README.md's GL_BACK probe instead.
"""
import json
import math
import os
import struct
import sys
import zlib

os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")

import numpy as np  # noqa: E402
from OpenGL import GL as gl  # noqa: E402
from OpenGL import GLU as glu  # noqa: E402
from OpenGL import arrays, osmesa  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
F = np.float32


def write_png(path, rgb):
    """8-bit RGB PNG, rows top first; `rgb` is an (h, w, >= 3) uint8 array."""
    h, w, _ = rgb.shape
    raw = b"".join(b"\0" + rgb[y, :, :3].tobytes() for y in range(h))

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data))

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n")
        f.write(chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)))
        f.write(chunk(b"IDAT", zlib.compress(raw, 9)))
        f.write(chunk(b"IEND", b""))


def gradient(p):
    """A smooth colour over the unit cube around the origin: red along x, green along y."""
    x, y, z = p
    return (0.5 + 0.45 * x, 0.5 + 0.45 * y, 0.5 - 0.4 * z)


def sphere(stacks=12, slices=24, theta_max=180.0, color=gradient):
    """Unit sphere (or, with `theta_max` < 180, a bowl open at the bottom... i.e. the cap from
    the top pole down to `theta_max`), counter-clockwise from outside, normals outwards."""
    pos, tris = [], []
    for i in range(stacks + 1):
        th = math.radians(theta_max) * i / stacks
        for j in range(slices + 1):
            ph = 2 * math.pi * j / slices
            pos.append((math.sin(th) * math.cos(ph), math.cos(th), -math.sin(th) * math.sin(ph)))
    row = slices + 1
    for i in range(stacks):
        for j in range(slices):
            a, b = i * row + j, (i + 1) * row + j
            if i > 0:
                tris.append((a, b, a + 1))
            if i < stacks - 1 or theta_max < 180.0:
                tris.append((a + 1, b, b + 1))
    return {"positions": pos, "normals": pos, "colors": [color(p) for p in pos],
            "triangles": tris}


def quad(cells=6, color=gradient):
    pos, tris = [], []
    for k in range(cells + 1):
        for i in range(cells + 1):
            pos.append((2 * i / cells - 1, 2 * k / cells - 1, 0.0))
    row = cells + 1
    for k in range(cells):
        for i in range(cells):
            a = k * row + i
            tris += [(a, a + 1, a + row + 1), (a, a + row + 1, a + row)]
    return {"positions": pos, "normals": [(0.0, 0.0, 1.0)] * len(pos),
            "colors": [color(p) for p in pos], "triangles": tris}


def mask_quad(cells=6):
    """A quad whose triangles have corners of their own, so that each triangle's alpha stays on
    one side of the 0.5 cutoff (Gouraud interpolation cannot cross it): about a third of them
    are cut (alpha 0.05-0.3 varying over the quad), the rest kept (0.7-0.95). RGB is the
    gradient. Mesa and illum then cut exactly the same triangles, whatever their last bits."""
    pos, tris, col = [], [], []
    for k in range(cells):
        for i in range(cells):
            x0, x1 = 2 * i / cells - 1, 2 * (i + 1) / cells - 1
            y0, y1 = 2 * k / cells - 1, 2 * (k + 1) / cells - 1
            corners = [(x0, y0, 0.0), (x1, y0, 0.0), (x1, y1, 0.0), (x0, y1, 0.0)]
            for j, tri in enumerate(((0, 1, 2), (0, 2, 3))):
                cut = (i + 2 * k + j) % 3 == 0
                base = len(pos)
                for c in tri:
                    p = corners[c]
                    a = 0.05 + 0.125 * (p[1] + 1) if cut else 0.7 + 0.125 * (p[0] + 1)
                    pos.append(p)
                    col.append((*gradient(p), a))
                tris.append((base, base + 1, base + 2))
    return {"positions": pos, "normals": [(0.0, 0.0, 1.0)] * len(pos), "colors": col,
            "triangles": tris}


def saturated(p):
    x, y, _ = p
    return (0.9 if x > 0 else 0.15, 0.2 + 0.6 * (0.5 + 0.5 * y), 0.85 if x <= 0 else 0.1)


MODES = {
    "ambient_and_diffuse": gl.GL_AMBIENT_AND_DIFFUSE,
    "diffuse": gl.GL_DIFFUSE,
    "ambient": gl.GL_AMBIENT,
    "specular": gl.GL_SPECULAR,
    "emission": gl.GL_EMISSION,
}
FACES = {"front": gl.GL_FRONT, "back": gl.GL_BACK, "front_and_back": gl.GL_FRONT_AND_BACK}

POINT = {"position": (1.5, 2.0, 3.0, 1.0), "diffuse": (0.7, 0.7, 0.65), "specular": (1, 1, 1)}
FILL = {"position": (-0.6, 0.3, 0.5, 0.0), "diffuse": (0.2, 0.25, 0.3), "specular": (0, 0, 0)}
BELOW = {"position": (0.0, -1.0, -0.3, 0.0), "diffuse": (0.2, 0.2, 0.15), "specular": (0, 0, 0)}

BASE = {"ambient": (0.2, 0.2, 0.2), "diffuse": (0.8, 0.8, 0.8), "specular": (0.5, 0.5, 0.5),
        "emission": (0.0, 0.0, 0.0), "shininess": 24.0}

SCENES = {
    # The default mode: the gradient is both ambient and diffuse, white highlights on top.
    "ambient_and_diffuse_sphere": dict(
        mesh=sphere(), mode="ambient_and_diffuse", face="front_and_back", lights=[POINT, FILL],
        material=BASE, eye=(0.3, 0.5, 3.2), global_ambient=(0.2, 0.2, 0.2)),
    # Diffuse only: the material's own reddish ambient stays under the coloured diffuse.
    "diffuse_quad": dict(
        mesh=quad(), mode="diffuse", face="front", lights=[POINT, FILL],
        material=dict(BASE, ambient=(0.6, 0.15, 0.1), specular=(0.1, 0.1, 0.1)), eye=(0.2, -0.3, 3.0),
        global_ambient=(0.25, 0.25, 0.25)),
    # The colours are the highlight's: a blue-grey diffuse sphere with coloured highlights.
    "specular_sphere": dict(
        mesh=sphere(color=saturated), mode="specular", face="front_and_back",
        lights=[POINT, FILL], material=dict(BASE, diffuse=(0.25, 0.3, 0.35), shininess=12.0),
        eye=(0.0, 0.4, 3.2), global_ambient=(0.2, 0.2, 0.2)),
    # The colours glow: emission plus a dim lit grey.
    "emission_quad": dict(
        mesh=quad(color=lambda p: tuple(0.6 * c for c in gradient(p))), mode="emission",
        face="front_and_back", lights=[FILL],
        material=dict(BASE, diffuse=(0.3, 0.3, 0.3), specular=(0, 0, 0)),
        eye=(-0.3, 0.2, 3.0), global_ambient=(0.2, 0.2, 0.2)),
    # A bowl seen from below with two-sided lighting: only the back (inside) material tracks
    # the colour, as emission; the outside keeps its plain grey front material. (Mesa 22.3.6
    # mis-renders GL_BACK with the ambient, diffuse and specular modes: see README.md.)
    "back_two_sided_bowl": dict(
        mesh=sphere(stacks=8, slices=24, theta_max=100.0,
                    color=lambda p: tuple(0.5 * c for c in gradient(p))),
        mode="emission", face="back", two_sided=True, lights=[POINT, FILL, BELOW],
        material=dict(BASE, diffuse=(0.45, 0.45, 0.45), specular=(0.2, 0.2, 0.2)),
        eye=(0.3, -1.2, 3.0), global_ambient=(0.2, 0.2, 0.2)),
    # GL_BACK in the modes Mesa 22.3.6 renders wrongly (README.md), rendered by Mesa through
    # the specification's symmetry instead ("mirror", see render()): only the inside tracks
    # the colour.
    "back_ambient_bowl": dict(
        mesh=sphere(stacks=8, slices=24, theta_max=100.0), mode="ambient", face="back",
        two_sided=True, lights=[POINT, FILL, BELOW],
        material=dict(BASE, diffuse=(0.3, 0.3, 0.3), specular=(0.2, 0.2, 0.2)),
        eye=(0.3, -1.2, 3.0), global_ambient=(0.6, 0.6, 0.6), mirror=True),
    "back_diffuse_bowl": dict(
        mesh=sphere(stacks=8, slices=24, theta_max=100.0), mode="diffuse", face="back",
        two_sided=True, lights=[POINT, FILL, BELOW],
        material=dict(BASE, diffuse=(0.45, 0.45, 0.45), specular=(0.2, 0.2, 0.2)),
        eye=(0.3, -1.2, 3.0), global_ambient=(0.2, 0.2, 0.2), mirror=True),
    "back_specular_bowl": dict(
        mesh=sphere(stacks=8, slices=24, theta_max=100.0, color=saturated), mode="specular",
        face="back", two_sided=True, lights=[POINT, FILL, BELOW],
        material=dict(BASE, diffuse=(0.3, 0.3, 0.3), shininess=6.0),
        eye=(0.3, -1.2, 3.0), global_ambient=(0.2, 0.2, 0.2), mirror=True),
    "back_ambient_and_diffuse_bowl": dict(
        mesh=sphere(stacks=8, slices=24, theta_max=100.0), mode="ambient_and_diffuse",
        face="back", two_sided=True, lights=[POINT, FILL, BELOW],
        material=dict(BASE, diffuse=(0.45, 0.45, 0.45), specular=(0.2, 0.2, 0.2)),
        eye=(0.3, -1.2, 3.0), global_ambient=(0.3, 0.3, 0.3), mirror=True),
    # Cut-outs by the vertex colour's alpha (glTF's MASK with COLOR_0's alpha): the diffuse
    # modes make it the lit alpha, and glAlphaFunc(GL_GEQUAL, 0.5) cuts a third of the
    # triangles; lit, and unlit (the colour as it is, alpha included).
    "mask_quad": dict(
        mesh=mask_quad(), mode="ambient_and_diffuse", face="front_and_back", lights=[POINT, FILL],
        material=BASE, eye=(0.3, -0.2, 3.0), global_ambient=(0.2, 0.2, 0.2), cutoff=0.5),
    "mask_unlit_quad": dict(
        mesh=mask_quad(), mode="ambient_and_diffuse", face="front_and_back", lights=[POINT, FILL],
        material=BASE, eye=(-0.2, 0.3, 3.0), global_ambient=(0.2, 0.2, 0.2), cutoff=0.5,
        lighting=False),
    # Flat shading: each triangle shows its last vertex's colour, lit there.
    "flat_sphere": dict(
        mesh=sphere(stacks=8, slices=16), mode="ambient_and_diffuse", face="front_and_back",
        lights=[POINT, FILL], material=BASE, eye=(0.4, 0.6, 3.2),
        global_ambient=(0.2, 0.2, 0.2), flat=True),
    # Flat shading with lighting off: each triangle shows its last vertex's colour as it is.
    "flat_unlit_sphere": dict(
        mesh=sphere(stacks=8, slices=16), mode="ambient_and_diffuse", face="front_and_back",
        lights=[POINT, FILL], material=BASE, eye=(-0.4, 0.5, 3.2),
        global_ambient=(0.2, 0.2, 0.2), flat=True, lighting=False),
}

SIZE = 64


def f32(v):
    return tuple(float(F(x)) for x in v)


def render(name, s, mirror=None):
    """Renders scene `s` (in its mirrored form with `mirror`, by default the scene's own
    choice) and writes its files as case `name`, or without a name returns the pixels."""
    mirror = s.get("mirror", False) if mirror is None else mirror
    w = h = SIZE
    ctx = osmesa.OSMesaCreateContextExt(osmesa.OSMESA_RGBA, 24, 0, 0, None)
    buf = arrays.GLubyteArray.zeros((h, w, 4))
    assert osmesa.OSMesaMakeCurrent(ctx, buf, gl.GL_UNSIGNED_BYTE, w, h)
    info = {k: gl.glGetString(getattr(gl, k)).decode() for k in ("GL_RENDERER", "GL_VERSION")}
    gl.glViewport(0, 0, w, h)
    gl.glDisable(gl.GL_DITHER)
    gl.glEnable(gl.GL_DEPTH_TEST)
    gl.glEnable(gl.GL_NORMALIZE)
    gl.glClearColor(0.1, 0.1, 0.1, 1.0)
    gl.glClear(gl.GL_COLOR_BUFFER_BIT | gl.GL_DEPTH_BUFFER_BIT)
    flat = s.get("flat", False)
    gl.glShadeModel(gl.GL_FLAT if flat else gl.GL_SMOOTH)

    gl.glMatrixMode(gl.GL_PROJECTION)
    gl.glLoadIdentity()
    glu.gluPerspective(40.0, w / h, 0.5, 40.0)
    gl.glMatrixMode(gl.GL_MODELVIEW)
    gl.glLoadIdentity()
    lighting = s.get("lighting", True)
    (gl.glEnable if lighting else gl.glDisable)(gl.GL_LIGHTING)
    cutoff = s.get("cutoff")
    if cutoff is not None:
        gl.glEnable(gl.GL_ALPHA_TEST)
        gl.glAlphaFunc(gl.GL_GEQUAL, cutoff)
    # Identity modelview: the light positions are in eye space.
    for i, light in enumerate(s["lights"]):
        gl.glEnable(gl.GL_LIGHT0 + i)
        gl.glLightfv(gl.GL_LIGHT0 + i, gl.GL_POSITION, light["position"])
        gl.glLightfv(gl.GL_LIGHT0 + i, gl.GL_DIFFUSE, (*light["diffuse"], 1.0))
        gl.glLightfv(gl.GL_LIGHT0 + i, gl.GL_SPECULAR, (*light["specular"], 1.0))
    gl.glLightModelfv(gl.GL_LIGHT_MODEL_AMBIENT, (*s["global_ambient"], 1.0))
    two_sided = s.get("two_sided", False)
    gl.glLightModeli(gl.GL_LIGHT_MODEL_TWO_SIDE, int(two_sided))
    glu.gluLookAt(*s["eye"], 0.0, 0.0, 0.0, 0.0, 1.0, 0.0)
    view = np.array(gl.glGetFloatv(gl.GL_MODELVIEW_MATRIX), F).reshape(16)
    proj = np.array(gl.glGetFloatv(gl.GL_PROJECTION_MATRIX), F).reshape(16)

    m = s["material"]
    for key, pname in (("ambient", gl.GL_AMBIENT), ("diffuse", gl.GL_DIFFUSE),
                       ("specular", gl.GL_SPECULAR), ("emission", gl.GL_EMISSION)):
        gl.glMaterialfv(gl.GL_FRONT_AND_BACK, pname, (*m[key], 1.0))
    gl.glMaterialf(gl.GL_FRONT_AND_BACK, gl.GL_SHININESS, m["shininess"])
    mesh = s["mesh"]
    pos = [f32(p) for p in mesh["positions"]]
    nrm = [f32(n) for n in mesh["normals"]]
    col = [f32(c) for c in mesh["colors"]]
    face, triangles, drawn_normals = FACES[s["face"]], mesh["triangles"], nrm
    if mirror:
        # OpenGL 2.1 §2.14.1 lights a back face with the back material and the negated normal.
        # So with both faces' materials equal, tracking GL_BACK on triangles (a, b, c) with
        # normals n draws what tracking GL_FRONT draws on (b, a, c) with normals -n: every
        # front face of one is a back face of the other, lit with the same material and
        # normal, and c stays the last vertex. Mesa renders GL_FRONT right.
        assert s["face"] == "back" and s["two_sided"]
        face = gl.GL_FRONT
        triangles = [(b, a, c) for a, b, c in triangles]
        drawn_normals = [tuple(float(F(-x)) for x in n) for n in nrm]
    # glColorMaterial before glEnable, as the specification recommends.
    gl.glColorMaterial(face, MODES[s["mode"]])
    gl.glEnable(gl.GL_COLOR_MATERIAL)

    gl.glBegin(gl.GL_TRIANGLES)
    for tri in triangles:
        for i in tri:
            gl.glColor4f(*col[i], *([] if len(col[i]) == 4 else [1.0]))
            gl.glNormal3f(*drawn_normals[i])
            gl.glVertex3f(*pos[i])
    gl.glEnd()
    gl.glFinish()
    err = gl.glGetError()
    assert err == gl.GL_NO_ERROR, err
    pixels = np.frombuffer(
        gl.glReadPixels(0, 0, w, h, gl.GL_RGBA, gl.GL_UNSIGNED_BYTE), np.uint8
    ).reshape(h, w, 4)[::-1]
    osmesa.OSMesaDestroyContext(ctx)
    if name is None:
        return pixels[:, :, :3]

    out = os.path.join(HERE, name)
    os.makedirs(out, exist_ok=True)
    write_png(os.path.join(out, "render.png"), pixels)
    fmt = lambda v: "[" + ", ".join(repr(float(x)) for x in v) + "]"  # noqa: E731
    if len(col[0]) == 4:
        # OBJ's colours have no alpha: the mesh goes into scene.toml, colours as RGBA.
        rows = lambda vs: "[" + ", ".join(fmt(v) for v in vs) + "]"  # noqa: E731
        tris = "[" + ", ".join(f"[{a}, {b}, {c}]" for a, b, c in mesh["triangles"]) + "]"
        mesh_toml = (f'{{ kind = "triangles", positions = {rows(pos)}, normals = {rows(nrm)}, '
                     f'colors = {rows(col)}, indices = {tris} }}')
    else:
        mesh_toml = '{ kind = "obj", file = "mesh.obj", use_mtl = false }'
        with open(os.path.join(out, "mesh.obj"), "w") as f:
            f.write(f"# {name}: written by make_references.py (v x y z r g b)\n")
            for p, c in zip(pos, col):
                f.write("v %r %r %r %r %r %r\n" % (*p, *c))
            for n in nrm:
                f.write("vn %r %r %r\n" % n)
            for a, b, c in mesh["triangles"]:
                f.write(f"f {a+1}//{a+1} {b+1}//{b+1} {c+1}//{c+1}\n")
    lights = "".join(f"""
[[light]]
position = {fmt(light['position'])}
space = "eye"
diffuse = {fmt(light['diffuse'])}
specular = {fmt(light['specular'])}
""" for light in s["lights"])
    with open(os.path.join(out, "scene.toml"), "w") as f:
        f.write(f"""# {name}: OpenGL reference scene, written by make_references.py; render.png is
# Mesa's fixed-function output ({info['GL_RENDERER']}, {info['GL_VERSION']}).
[camera]
view = {fmt(view)}
projection = {fmt(proj)}
{lights}
[light_model]
ambient = {fmt(s['global_ambient'])}
two_sided = {str(two_sided).lower()}{'' if lighting else chr(10) + 'lighting = false'}

[[object]]
mesh = {mesh_toml}
material = {{ ambient = {fmt(m['ambient'])}, diffuse = {fmt(m['diffuse'])}, specular = {fmt(m['specular'])}, emission = {fmt(m['emission'])}, shininess = {m['shininess']!r}{'' if cutoff is None else f', alpha_cutoff = {cutoff!r}'} }}

[render]
width = {w}
height = {h}
background = [0.1, 0.1, 0.1]
shading = "{'flat' if flat else 'gouraud'}"
color_material = {{ face = "{s['face']}", mode = "{s['mode']}" }}
""")
    return info


def check_mirror():
    """The mirrored form must draw what Mesa draws directly where Mesa is right: GL_BACK with
    GL_EMISSION (the bowl) gives the same bytes both ways."""
    s = SCENES["back_two_sided_bowl"]
    direct, mirrored = render(None, s, False), render(None, s, True)
    worst = int(np.abs(direct.astype(int) - mirrored.astype(int)).max())
    assert worst == 0, f"the mirrored emission bowl differs by {worst}/255"


def probe(face, mode, how):
    """README.md's probe: the inside colour of a back-facing quad under two-sided lighting, one
    black light, global ambient 0.2 and the constant colour (0.25, 0.5, 0.75) tracked by
    colour material (`how = "color_material"`) or set by glMaterialfv(face, mode) before each
    vertex inside glBegin/glEnd with colour material off (`"material"`)."""
    w = h = 8
    ctx = osmesa.OSMesaCreateContextExt(osmesa.OSMESA_RGBA, 24, 0, 0, None)
    buf = arrays.GLubyteArray.zeros((h, w, 4))
    assert osmesa.OSMesaMakeCurrent(ctx, buf, gl.GL_UNSIGNED_BYTE, w, h)
    gl.glViewport(0, 0, w, h)
    gl.glDisable(gl.GL_DITHER)
    gl.glClear(gl.GL_COLOR_BUFFER_BIT)
    gl.glEnable(gl.GL_LIGHTING)
    gl.glEnable(gl.GL_LIGHT0)
    gl.glLightfv(gl.GL_LIGHT0, gl.GL_DIFFUSE, (0.0, 0.0, 0.0, 1.0))
    gl.glLightfv(gl.GL_LIGHT0, gl.GL_SPECULAR, (0.0, 0.0, 0.0, 1.0))
    gl.glLightModelfv(gl.GL_LIGHT_MODEL_AMBIENT, (0.2, 0.2, 0.2, 1.0))
    gl.glLightModeli(gl.GL_LIGHT_MODEL_TWO_SIDE, 1)
    color = (0.25, 0.5, 0.75, 1.0)
    if how == "color_material":
        gl.glColorMaterial(face, mode)
        gl.glEnable(gl.GL_COLOR_MATERIAL)
    gl.glBegin(gl.GL_TRIANGLES)
    for x, y in [(-1, -1), (-1, 1), (1, 1), (-1, -1), (1, 1), (1, -1)]:  # clockwise: back
        if how == "color_material":
            gl.glColor4f(*color)
        else:
            gl.glMaterialfv(face, mode, color)
        gl.glNormal3f(0.0, 0.0, -1.0)
        gl.glVertex3f(0.9 * x, 0.9 * y, 0.0)
    gl.glEnd()
    gl.glFinish()
    px = np.frombuffer(gl.glReadPixels(0, 0, w, h, gl.GL_RGBA, gl.GL_UNSIGNED_BYTE), np.uint8)
    osmesa.OSMesaDestroyContext(ctx)
    return tuple(int(v) for v in px.reshape(h, w, 4)[h // 2, w // 2, :3])


if __name__ == "__main__" and sys.argv[1:] == ["--probe"]:
    for mode in ("ambient", "diffuse", "specular", "ambient_and_diffuse", "emission"):
        for face in ("back", "front_and_back"):
            got = {how: probe(FACES[face], MODES[mode], how)
                   for how in ("color_material", "material")}
            print(f"{mode:20} {face:15} {got}")
    sys.exit(0)

if __name__ == "__main__":
    check_mirror()
    infos = {name: render(name, s) for name, s in SCENES.items()}
    print(json.dumps(next(iter(infos.values()))))
