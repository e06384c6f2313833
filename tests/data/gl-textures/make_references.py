#!/usr/bin/env python3
"""Renders the textured OpenGL references in this folder with Mesa's real fixed-function
pipeline (OSMesa + PyOpenGL, no shaders) and writes, per scene, what illum needs to draw the
same thing: `scene.toml` (the camera as the matrices GL used, read back), `mesh.obj` (v, vt, vn),
`texture.png` (the exact bytes uploaded to GL) and `render.png` (GL's 8-bit RGB output, row 0
at the top).

Textures are GL_SRGB8_ALPHA8 (OpenGL 2.1's sRGB textures: decoded to linear before filtering,
as illum reads colour textures), their mipmaps made by Mesa (glGenerateMipmap). Lighting is
per vertex (GL_SMOOTH), GL_NORMALIZE on, dithering off, an 8-bit framebuffer.

Run from anywhere: `PYOPENGL_PLATFORM=osmesa python3 make_references.py` (Debian: libosmesa6,
python3-opengl, python3-numpy).
"""
import json
import os
import struct
import zlib

os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")

import numpy as np  # noqa: E402
from OpenGL import GL as gl  # noqa: E402
from OpenGL import GLU as glu  # noqa: E402
from OpenGL import arrays, osmesa  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))


def write_png(path, rgba, channels):
    """8-bit PNG, rows top first; `rgba` is an (h, w, channels) uint8 array."""
    h, w, _ = rgba.shape
    kind = {3: 2, 4: 6}[channels]
    raw = b"".join(b"\0" + rgba[y, :, :channels].tobytes() for y in range(h))

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data))

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n")
        f.write(chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, kind, 0, 0, 0)))
        f.write(chunk(b"IDAT", zlib.compress(raw, 9)))
        f.write(chunk(b"IEND", b""))


def pattern_texture(n=32):
    """Colour blocks and a smooth ramp, with alpha falling left to right (DECAL/REPLACE show it)."""
    t = np.zeros((n, n, 4), np.uint8)
    for y in range(n):
        for x in range(n):
            block = ((x // 8) + (y // 8)) % 2
            t[y, x, 0] = 230 if block else 40
            t[y, x, 1] = (x * 255) // (n - 1)
            t[y, x, 2] = (y * 255) // (n - 1)
            t[y, x, 3] = 255 - (x * 200) // (n - 1)
    return t


def mask_texture(n=16, levels=(0, 60, 120, 170, 230, 255)):
    """An opacity mask: diagonal stripes of `levels` in the red channel. Green and blue are not
    the red (the opacity is the red channel alone), alpha is opaque."""
    t = np.zeros((n, n, 4), np.uint8)
    for y in range(n):
        for x in range(n):
            r = levels[((x // 2) + (y // 2)) % len(levels)]
            t[y, x] = (r, 255 - r, 77, 255)
    return t


def checker_texture(n=256, squares=16):
    t = np.zeros((n, n, 4), np.uint8)
    for y in range(n):
        for x in range(n):
            on = ((x * squares // n) + (y * squares // n)) % 2
            t[y, x] = (235, 225, 200, 255) if on else (30, 60, 120, 255)
    return t


MIN = {
    "nearest": gl.GL_NEAREST,
    "linear": gl.GL_LINEAR,
    "nearest-mipmap-nearest": gl.GL_NEAREST_MIPMAP_NEAREST,
    "linear-mipmap-nearest": gl.GL_LINEAR_MIPMAP_NEAREST,
    "nearest-mipmap-linear": gl.GL_NEAREST_MIPMAP_LINEAR,
    "linear-mipmap-linear": gl.GL_LINEAR_MIPMAP_LINEAR,
}
MAG = {"nearest": gl.GL_NEAREST, "linear": gl.GL_LINEAR}
WRAP = {
    "repeat": gl.GL_REPEAT,
    "clamp-to-edge": gl.GL_CLAMP_TO_EDGE,
    "mirrored-repeat": gl.GL_MIRRORED_REPEAT,
}
ENV = {"modulate": gl.GL_MODULATE, "replace": gl.GL_REPLACE, "decal": gl.GL_DECAL}

# A unit quad facing +z, texture coordinates beyond [0, 1] so that the wrap mode shows.
QUAD = {
    "positions": [(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)],
    "st": [(-0.5, 1.5), (1.5, 1.5), (1.5, -0.5), (-0.5, -0.5)],
    "triangles": [(0, 1, 2), (0, 2, 3)],
}


# The same quad with texture coordinates in [0, 1]: each texture once, magnified.
QUAD_ONCE = dict(QUAD, st=[(0.0, 1.0), (1.0, 1.0), (1.0, 0.0), (0.0, 0.0)])


def floor(size=16.0, cells=8, repeats=4.0):
    pos, st, tris = [], [], []
    for k in range(cells + 1):
        for i in range(cells + 1):
            u, v = i / cells, k / cells
            pos.append(((u - 0.5) * size, 0.0, (v - 0.5) * size))
            st.append((u * repeats, v * repeats))
    row = cells + 1
    for k in range(cells):
        for i in range(cells):
            a = k * row + i
            tris += [(a, a + row, a + row + 1), (a, a + row + 1, a + 1)]
    return {"positions": pos, "st": st, "triangles": tris, "normal": (0, 1, 0)}


MATERIAL = {
    "ambient": (0.3, 0.3, 0.3),
    "diffuse": (0.8, 0.75, 0.7),
    "specular": (0.6, 0.6, 0.6),
    "shininess": 20.0,
}

SCENES = {
    "modulate_repeat": dict(
        mesh=QUAD, texture="pattern", env="modulate", min="linear", mag="linear", wrap="repeat",
        size=(64, 64), eye=(0.4, 0.3, 3.2), color_control="single-color",
    ),
    "replace_clamp": dict(
        mesh=QUAD, texture="pattern", env="replace", min="nearest", mag="nearest",
        wrap="clamp-to-edge", size=(64, 64), eye=(-0.3, 0.5, 3.0), color_control="single-color",
    ),
    "decal_mirrored": dict(
        mesh=QUAD, texture="pattern", env="decal", min="linear", mag="linear",
        wrap="mirrored-repeat", size=(64, 64), eye=(0.0, -0.4, 3.1), color_control="single-color",
    ),
    "separate_specular": dict(
        mesh=QUAD, texture="pattern", env="modulate", min="linear", mag="linear", wrap="repeat",
        size=(64, 64), eye=(0.2, 0.1, 2.8), color_control="separate-specular-color",
    ),
    "floor_trilinear": dict(
        mesh=floor(), texture="checker", env="modulate", min="linear-mipmap-linear",
        mag="linear", wrap="repeat", size=(128, 96), eye=(0.0, 0.6, 7.5),
        target=(0.0, 0.0, -4.0), color_control="single-color",
    ),
    # Nearest texels, so that no fragment's alpha lies within rounding of the cutoff (texel
    # alphas are k/255: 152 and 159 either side of 0.6 · 255 = 153).
    "cutout_alpha_test": dict(
        mesh=QUAD, texture="pattern", env="modulate", min="nearest", mag="nearest", wrap="repeat",
        size=(64, 64), eye=(0.1, 0.2, 3.0), color_control="single-color", cutoff=0.6,
    ),
    # Opacity textures (illum's `opacity_texture`, MTL's `map_d`): the mask's red channel
    # multiplies the alpha before the alpha test. An OpenGL 2.1 program does this in one of two
    # ways, both here: baked into the diffuse texture's alpha (`baked`: only right for
    # MODULATE with one sampler and texel grid), or on a second texture unit holding the red
    # channel as a GL_ALPHA8 texture with GL_MODULATE (`unit`: Av = Ap·At after unit 0, with
    # its own sampler and texture matrix), which is what illum's second sampler does. Nearest
    # texels, with no product within 1/255 of the cutoff (checked below).
    "opacity_baked_modulate": dict(
        mesh=QUAD, texture="pattern", env="modulate", min="nearest", mag="nearest", wrap="repeat",
        size=(64, 64), eye=(0.1, 0.2, 3.0), color_control="single-color", cutoff=0.405,
        opacity=dict(how="baked", size=32, min="nearest", mag="nearest", wrap="repeat",
                     levels=(0, 90, 170, 255)),
    ),
    "opacity_unit_decal": dict(
        mesh=QUAD, texture="pattern", env="decal", min="nearest", mag="nearest",
        wrap="mirrored-repeat", size=(64, 64), eye=(-0.2, 0.1, 3.0),
        color_control="single-color", cutoff=0.5, alpha=0.9,
        opacity=dict(how="unit", size=16, min="nearest", mag="nearest", wrap="mirrored-repeat",
                     scale=(0.75, 1.25)),
    ),
    "opacity_only": dict(
        mesh=QUAD, texture=None, env="modulate", min="nearest", mag="nearest", wrap="repeat",
        size=(64, 64), eye=(0.3, -0.2, 3.0), color_control="single-color",
        cutoff=0.5, opacity=dict(how="unit", size=16, min="nearest", mag="nearest",
                                 wrap="clamp-to-edge", scale=(1.0, 1.0)),
    ),
    # An OBJ whose MTL has `map_Kd` and `map_d`, loaded as illum loads MTL maps: OpenGL's
    # default sampler (nearest-mipmap-linear / linear, repeat) and a cut-out at 0.5. Linear
    # filtering puts some fragments' alpha within rounding of the cutoff (the test allows those
    # pixels only).
    "mtl_map_d": dict(
        mesh=QUAD_ONCE, texture="pattern", env="modulate", min="nearest-mipmap-linear",
        mag="linear", wrap="repeat", size=(64, 64), eye=(0.2, -0.1, 3.0),
        color_control="single-color", cutoff=0.5, mtl=True,
        opacity=dict(how="unit", size=16, min="nearest-mipmap-linear", mag="linear",
                     wrap="repeat"),
    ),
    "floor_nearest_mipmap": dict(
        mesh=floor(), texture="checker", env="modulate", min="nearest-mipmap-nearest",
        mag="nearest", wrap="repeat", size=(128, 96), eye=(0.0, 0.6, 7.5),
        target=(0.0, 0.0, -4.0), color_control="single-color",
    ),
}

LIGHT_EYE_POSITION = (0.3, 0.5, 1.0, 0.0)  # directional, in eye space


def bind_texture(unit, texels, internal, fmt, s, env):
    """Texture unit `unit`: `texels` (rows in file order: t = 0 is the image's top row, as illum
    reads it) with Mesa's mipmaps, the sampler state of `s` and texture environment `env`."""
    th, tw = texels.shape[:2]
    gl.glActiveTexture(gl.GL_TEXTURE0 + unit)
    gl.glEnable(gl.GL_TEXTURE_2D)
    gl.glBindTexture(gl.GL_TEXTURE_2D, gl.glGenTextures(1))
    gl.glTexImage2D(gl.GL_TEXTURE_2D, 0, internal, tw, th, 0, fmt, gl.GL_UNSIGNED_BYTE,
                    texels.tobytes())
    gl.glGenerateMipmap(gl.GL_TEXTURE_2D)
    gl.glTexParameteri(gl.GL_TEXTURE_2D, gl.GL_TEXTURE_MIN_FILTER, MIN[s["min"]])
    gl.glTexParameteri(gl.GL_TEXTURE_2D, gl.GL_TEXTURE_MAG_FILTER, MAG[s["mag"]])
    gl.glTexParameteri(gl.GL_TEXTURE_2D, gl.GL_TEXTURE_WRAP_S, WRAP[s["wrap"]])
    gl.glTexParameteri(gl.GL_TEXTURE_2D, gl.GL_TEXTURE_WRAP_T, WRAP[s["wrap"]])
    gl.glTexEnvi(gl.GL_TEXTURE_ENV, gl.GL_TEXTURE_ENV_MODE, env)


def check_cutoff_margin(s, tex, mask, alpha):
    """With nearest texels every fragment's alpha is one of a few products: none may lie within
    1/255 of the cutoff, where the last bits (and, baked, the 8-bit rounding) would decide."""
    ops = {int(v) for v in mask[:, :, 0].ravel()}
    if tex is None or s["env"] == "decal":
        bases = {alpha}
    elif s["env"] == "replace":
        bases = {int(a) / 255 for a in tex[:, :, 3].ravel()}
    else:
        bases = {alpha * int(a) / 255 for a in tex[:, :, 3].ravel()}
    closest = min(abs(b * o / 255 - s["cutoff"]) for b in bases for o in ops)
    assert closest > 1 / 255, f"an alpha within {closest} of the cutoff"


def render(name, s):
    w, h = s["size"]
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
    gl.glShadeModel(gl.GL_SMOOTH)

    gl.glMatrixMode(gl.GL_PROJECTION)
    gl.glLoadIdentity()
    glu.gluPerspective(40.0, w / h, 0.5, 40.0)
    gl.glMatrixMode(gl.GL_MODELVIEW)
    gl.glLoadIdentity()
    gl.glEnable(gl.GL_LIGHTING)
    gl.glEnable(gl.GL_LIGHT0)
    gl.glLightfv(gl.GL_LIGHT0, gl.GL_POSITION, LIGHT_EYE_POSITION)  # identity modelview: eye
    gl.glLightModelfv(gl.GL_LIGHT_MODEL_AMBIENT, (0.2, 0.2, 0.2, 1.0))
    control = {
        "single-color": gl.GL_SINGLE_COLOR,
        "separate-specular-color": gl.GL_SEPARATE_SPECULAR_COLOR,
    }[s["color_control"]]
    gl.glLightModeli(gl.GL_LIGHT_MODEL_COLOR_CONTROL, control)
    target = s.get("target", (0.0, 0.0, 0.0))
    glu.gluLookAt(*s["eye"], *target, 0.0, 1.0, 0.0)
    view = np.array(gl.glGetFloatv(gl.GL_MODELVIEW_MATRIX), np.float32).reshape(16)
    proj = np.array(gl.glGetFloatv(gl.GL_PROJECTION_MATRIX), np.float32).reshape(16)

    m = MATERIAL
    alpha = s.get("alpha", 1.0)
    for key, pname in (("ambient", gl.GL_AMBIENT), ("diffuse", gl.GL_DIFFUSE),
                       ("specular", gl.GL_SPECULAR)):
        # The lit colour's alpha is the diffuse material's (§2.14.1).
        gl.glMaterialfv(gl.GL_FRONT_AND_BACK, pname, (*m[key], alpha))
    gl.glMaterialf(gl.GL_FRONT_AND_BACK, gl.GL_SHININESS, m["shininess"])

    tex = {"pattern": pattern_texture, "checker": checker_texture,
           None: lambda: None}[s["texture"]]()
    op = s.get("opacity")
    mask = None
    if op:
        mask = mask_texture(op["size"], op.get("levels", (0, 60, 120, 170, 230, 255)))
        if op["mag"] == "nearest":
            check_cutoff_margin(s, tex, mask, alpha)
    gl.glPixelStorei(gl.GL_UNPACK_ALIGNMENT, 1)
    unit = 0
    if tex is not None:
        uploaded = tex
        if op and op["how"] == "baked":
            # Alpha × the mask's red, rounded to 8 bits as an OpenGL 2.1 program would store it.
            assert mask.shape == tex.shape and s["env"] == "modulate"
            uploaded = tex.copy()
            uploaded[:, :, 3] = (tex[:, :, 3].astype(np.uint32) * mask[:, :, 0] + 127) // 255
        bind_texture(unit, uploaded, gl.GL_SRGB8_ALPHA8, gl.GL_RGBA, s, ENV[s["env"]])
        unit += 1
    if op and op["how"] == "unit":
        # The red channel as an alpha texture: GL_MODULATE then gives Av = Ap·At, Cv = Cp.
        red = np.ascontiguousarray(mask[:, :, 0])
        bind_texture(unit, red, gl.GL_ALPHA8, gl.GL_ALPHA, op, gl.GL_MODULATE)
        sx, sy = op.get("scale", (1.0, 1.0))
        gl.glMatrixMode(gl.GL_TEXTURE)
        gl.glLoadIdentity()
        gl.glScalef(sx, sy, 1.0)
        gl.glMatrixMode(gl.GL_MODELVIEW)
        unit += 1
    gl.glActiveTexture(gl.GL_TEXTURE0)
    cutoff = ""
    if "cutoff" in s:
        # glTF's MASK: kept where alpha >= cutoff.
        gl.glEnable(gl.GL_ALPHA_TEST)
        gl.glAlphaFunc(gl.GL_GEQUAL, s["cutoff"])
        cutoff = f", alpha_cutoff = {s['cutoff']!r}"

    mesh = s["mesh"]
    normal = mesh.get("normal", (0, 0, 1))
    gl.glBegin(gl.GL_TRIANGLES)
    for tri in mesh["triangles"]:
        for i in tri:
            gl.glNormal3f(*normal)
            for k in range(unit):
                gl.glMultiTexCoord2f(gl.GL_TEXTURE0 + k, *mesh["st"][i])
            gl.glVertex3f(*mesh["positions"][i])
    gl.glEnd()
    gl.glFinish()
    err = gl.glGetError()
    assert err == gl.GL_NO_ERROR, err
    pixels = np.frombuffer(
        gl.glReadPixels(0, 0, w, h, gl.GL_RGBA, gl.GL_UNSIGNED_BYTE), np.uint8
    ).reshape(h, w, 4)[::-1]
    osmesa.OSMesaDestroyContext(ctx)

    out = os.path.join(HERE, name)
    os.makedirs(out, exist_ok=True)
    write_png(os.path.join(out, "render.png"), pixels, 3)
    if tex is not None:
        write_png(os.path.join(out, "texture.png"), tex, 4)
    if mask is not None:
        write_png(os.path.join(out, "opacity.png"), mask, 4)
    with open(os.path.join(out, "mesh.obj"), "w") as f:
        f.write(f"# {name}: written by make_references.py\n")
        if s.get("mtl"):
            f.write("mtllib mesh.mtl\nusemtl textured\n")
        for p in mesh["positions"]:
            f.write("v %r %r %r\n" % tuple(float(np.float32(x)) for x in p))
        for st in mesh["st"]:
            # OBJ's v = 0 is the image's bottom row: v = 1 - t.
            f.write("vt %r %r\n" % (float(st[0]), 1.0 - float(st[1])))
        f.write("vn %r %r %r\n" % tuple(float(x) for x in normal))
        for a, b, c in mesh["triangles"]:
            f.write(f"f {a+1}/{a+1}/1 {b+1}/{b+1}/1 {c+1}/{c+1}/1\n")
    fmt = lambda v: "[" + ", ".join(repr(float(x)) for x in v) + "]"  # noqa: E731
    textures = ""
    if tex is not None:
        textures += (f', texture = {{ file = "texture.png", min_filter = "{s["min"]}", '
                     f'mag_filter = "{s["mag"]}", wrap = "{s["wrap"]}" }}')
    if op:
        scale = "" if op["how"] == "baked" else f', scale = {fmt(op.get("scale", (1, 1)))}'
        textures += (f', opacity_texture = {{ file = "opacity.png", min_filter = "{op["min"]}", '
                     f'mag_filter = "{op["mag"]}", wrap = "{op["wrap"]}"{scale} }}')
    alpha_key = f", alpha = {alpha!r}" if alpha != 1.0 else ""
    material = f"""material = {{ ambient = {fmt(m['ambient'])}, diffuse = {fmt(m['diffuse'])}, specular = {fmt(m['specular'])}, shininess = {m['shininess']!r}{alpha_key}, texture_env = "{s['env']}"{cutoff}{textures} }}\n"""
    use_mtl = ", use_mtl = false"
    if s.get("mtl"):
        # The MTL's own material, its maps with OpenGL's default sampler and a 0.5 cut-out.
        assert s["min"] == op["min"] == "nearest-mipmap-linear" and s["cutoff"] == 0.5
        material, use_mtl = "", ""
        with open(os.path.join(out, "mesh.mtl"), "w") as f:
            f.write(f"# {name}: written by make_references.py\nnewmtl textured\n")
            for key, stmt in (("ambient", "Ka"), ("diffuse", "Kd"), ("specular", "Ks")):
                f.write(f"{stmt} %r %r %r\n" % tuple(float(x) for x in m[key]))
            f.write(f"Ns {m['shininess']!r}\nmap_Kd texture.png\nmap_d opacity.png\n")
    with open(os.path.join(out, "scene.toml"), "w") as f:
        f.write(f"""# {name}: OpenGL reference scene, written by make_references.py; render.png is
# Mesa's fixed-function output ({info['GL_RENDERER']}, {info['GL_VERSION']}).
[camera]
view = {fmt(view)}
projection = {fmt(proj)}

[[light]]
position = {fmt(LIGHT_EYE_POSITION)}
space = "eye"

[light_model]
ambient = [0.2, 0.2, 0.2]
color_control = "{s['color_control']}"

[[object]]
mesh = {{ kind = "obj", file = "mesh.obj"{use_mtl} }}
{material}
[render]
width = {w}
height = {h}
background = [0.1, 0.1, 0.1]
""")
    return info


if __name__ == "__main__":
    infos = {name: render(name, s) for name, s in SCENES.items()}
    print(json.dumps(next(iter(infos.values()))))
