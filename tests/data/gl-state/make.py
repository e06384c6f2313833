"""OpenGL state references for illum's local renderer, from Mesa's real fixed-function GL through
OSMesa + PyOpenGL, in the format of tests/data/gl (shared/refs/gl): per case a folder with
scene.json (every matrix, light, material and mesh as GL was given them, plus the state this
folder is about) and render_rgb16.png (round(clamp(v,0,1)·65535) of an RGBA32F render, row 0 at
the top, linear). Meshes go to meshes/ as OBJ (`v`, `vn`, `f a//a b//b c//c`).

    PYOPENGL_PLATFORM=osmesa python3 tests/data/gl-state/make.py

Cases:
  dir_cone          directional lights (w = 0) with spot cones: one inside its cone (cos^5),
                    one outside (its ambient and diffuse vanish), plus a dim point light
  (the culling cases use two-sided lighting, so that back faces show their own material)
  cull_back         GL_CULL_FACE, glCullFace(GL_BACK): an open bowl loses its inside
  cull_front        glCullFace(GL_FRONT): the bowl loses its outside
  cull_front_and_back  glCullFace(GL_FRONT_AND_BACK): no polygon is drawn
  front_face_cw     glFrontFace(GL_CW), GL_BACK culled, two-sided lighting: the bowl's inside is
                    now its front (front material, unflipped normal)
  normalize_off     GL_NORMALIZE off: a sphere scaled by 0.6 and mesh normals of length 0.8
  rescale_normal    GL_NORMALIZE off, GL_RESCALE_NORMAL on: the same scene
  (the alpha cases: GL_ALPHA_TEST, glAlphaFunc(GL_GEQUAL, 0.5), two-sided lighting)
  back_alpha_cut    the bowl's back material has diffuse alpha 0.3: its inside is cut away
  front_alpha_cut   the front materials have alpha 0.3, the back ones 1: the bowl's outside and
                    the floor are cut away
  separate_specular_gouraud  GL_SEPARATE_SPECULAR_COLOR with no texture on a coarse Gouraud
                    sphere whose per-vertex sum clamps: the primary and secondary colours are
                    clamped and interpolated apart, then added
"""

import json
import math
import os
import struct
import zlib

os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")

import numpy as np  # noqa: E402
from OpenGL import GL, GLU, osmesa  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
SIZE = 96


def sphere(stacks, slices, normal_length=1.0):
    v, n, f = [], [], []
    for i in range(stacks + 1):
        th = math.pi * i / stacks
        for j in range(slices + 1):
            ph = 2 * math.pi * j / slices
            p = (math.sin(th) * math.cos(ph), math.cos(th), -math.sin(th) * math.sin(ph))
            v.append(p)
            n.append(tuple(normal_length * c for c in p))
    for i in range(stacks):
        for j in range(slices):
            a, b = i * (slices + 1) + j, (i + 1) * (slices + 1) + j
            if i > 0:
                f.append((a, b, a + 1))
            if i < stacks - 1:
                f.append((a + 1, b, b + 1))
    return v, n, f


def bowl(stacks, slices):
    """The lower half of a unit sphere (open at y = 0), outward normals, CCW seen from outside."""
    v, n, f = [], [], []
    for i in range(stacks + 1):
        th = math.pi / 2 + (math.pi / 2) * i / stacks
        for j in range(slices + 1):
            ph = 2 * math.pi * j / slices
            p = (math.sin(th) * math.cos(ph), math.cos(th), -math.sin(th) * math.sin(ph))
            v.append(p)
            n.append(p)
    for i in range(stacks):
        for j in range(slices):
            a, b = i * (slices + 1) + j, (i + 1) * (slices + 1) + j
            f.append((a, b, a + 1))
            if i < stacks - 1:
                f.append((a + 1, b, b + 1))
    return v, n, f


def plane(cells, size):
    v, n, f = [], [], []
    for i in range(cells + 1):
        for j in range(cells + 1):
            v.append((size * (j / cells - 0.5), 0.0, size * (i / cells - 0.5)))
            n.append((0.0, 1.0, 0.0))
    for i in range(cells):
        for j in range(cells):
            a, b = i * (cells + 1) + j, (i + 1) * (cells + 1) + j
            f.append((a, b, a + 1))
            f.append((a + 1, b, b + 1))
    return v, n, f


def f32(x):
    return float(np.float32(x))


def write_obj(name, mesh):
    v, n, f = mesh
    os.makedirs(os.path.join(HERE, "meshes"), exist_ok=True)
    with open(os.path.join(HERE, "meshes", name), "w") as out:
        for p in v:
            out.write("v %r %r %r\n" % tuple(f32(c) for c in p))
        for p in n:
            out.write("vn %r %r %r\n" % tuple(f32(c) for c in p))
        for t in f:
            out.write("f %d//%d %d//%d %d//%d\n" % (t[0] + 1, t[0] + 1, t[1] + 1, t[1] + 1, t[2] + 1, t[2] + 1))
    return "meshes/" + name


MESHES = {
    "sphere": ("sphere_16x32.obj", sphere(16, 32)),
    "sphere_short": ("sphere_16x32_n08.obj", sphere(16, 32, 0.8)),
    "bowl": ("bowl_8x32.obj", bowl(8, 32)),
    "sphere_coarse": ("sphere_6x12.obj", sphere(6, 12)),
    "plane": ("plane_8x8.obj", plane(8, 6.0)),
}


def read_back(path):
    """The mesh as float32, the way the OBJ file stores it."""
    v, n, f = MESHES[path][1]
    return np.float32(v), np.float32(n), f


def mat(ambient, diffuse, specular, shininess, emission=(0, 0, 0), alpha=1.0):
    return {
        "ambient": list(ambient) + [1.0],
        "diffuse": list(diffuse) + [alpha],
        "specular": list(specular) + [1.0],
        "emission": list(emission) + [1.0],
        "shininess": shininess,
    }


GREY = mat((0.2, 0.2, 0.2), (0.7, 0.7, 0.7), (0.3, 0.3, 0.3), 20.0)
BRASS = mat((0.329412, 0.223529, 0.027451), (0.780392, 0.568627, 0.113725), (0.992157, 0.941176, 0.807843), 27.8974)
BLUE = mat((0.05, 0.05, 0.2), (0.2, 0.3, 0.8), (0.5, 0.5, 0.5), 40.0)


def light(position, diffuse, specular=None, ambient=(0, 0, 0), spot_direction=(0, 0, -1), cutoff=180.0, exponent=0.0, attenuation=(1, 0, 0)):
    return {
        "given_in": "world",
        "position_given": list(position),
        "ambient": list(ambient) + [1.0],
        "diffuse": list(diffuse) + [1.0],
        "specular": list(specular if specular is not None else diffuse) + [1.0],
        "spot_direction_given": list(spot_direction),
        "spot_cutoff_deg": cutoff,
        "spot_exponent": exponent,
        "attenuation": list(attenuation),
    }


def rot_y(deg, v):
    a = math.radians(deg)
    return (math.cos(a) * v[0] + math.sin(a) * v[2], v[1], -math.sin(a) * v[0] + math.cos(a) * v[2])


def translate_scale(t, s):
    m = np.identity(4)
    m[:3, :3] *= s
    m[:3, 3] = t
    return m


def rotate_x(deg):
    a = math.radians(deg)
    m = np.identity(4)
    m[1, 1], m[1, 2], m[2, 1], m[2, 2] = math.cos(a), -math.sin(a), math.sin(a), math.cos(a)
    return m


SUN = tuple(c / math.sqrt(0.3**2 + 0.6**2 + 1) for c in (0.3, 0.6, 1.0))
SUN_AXIS = rot_y(15.0, tuple(-c for c in SUN))  # 15° off the light's direction of travel
SUN2 = tuple(c / math.sqrt(1 + 0.5**2 + 0.5**2) for c in (-1.0, 0.5, 0.5))

BOWL_OBJECTS = [
    ("bowl", "bowl", BRASS, BLUE, translate_scale((0, 0.2, 0), 1.0) @ rotate_x(35.0)),
    ("floor", "plane", GREY, GREY, translate_scale((0, -1.2, 0), 1.0)),
]
BOWL_LIGHTS = [
    light((1.0, 3.0, 4.0, 1.0), (0.9, 0.9, 0.9)),
    light((-0.3, 1.0, 0.2, 0.0), (0.3, 0.3, 0.35)),
    # From below and behind: lights the outward normals of the bowl's far wall.
    light((0.4, -1.0, -0.6, 0.0), (0.5, 0.45, 0.4)),
]

def with_alpha(m, alpha):
    return dict(m, diffuse=m["diffuse"][:3] + [alpha])


# Two-sided lighting with one side's lit alpha (its diffuse alpha, §2.14.1) below the cutoff.
BACK_CUT_OBJECTS = [("bowl", "bowl", BRASS, with_alpha(BLUE, 0.3), BOWL_OBJECTS[0][4]), BOWL_OBJECTS[1]]
FRONT_CUT_OBJECTS = [("bowl", "bowl", with_alpha(BRASS, 0.3), BLUE, BOWL_OBJECTS[0][4]),
                     ("floor", "plane", with_alpha(GREY, 0.3), GREY, BOWL_OBJECTS[1][4])]
# Bright enough that diffuse + specular passes 1 at the vertices round the highlight.
WHITE = mat((0.2, 0.2, 0.2), (0.75, 0.7, 0.65), (0.8, 0.8, 0.8), 4.0)

CASES = {
    "dir_cone": dict(
        objects=[
            ("sphere", "sphere", BRASS, BRASS, translate_scale((0, 0, 0), 1.0)),
            ("floor", "plane", GREY, GREY, translate_scale((0, -1.0, 0), 1.0)),
        ],
        lights=[
            light(SUN + (0.0,), (0.8, 0.75, 0.6), spot_direction=SUN_AXIS, cutoff=30.0, exponent=5.0),
            light(SUN2 + (0.0,), (0.6, 0.2, 0.2), ambient=(0.4, 0.4, 0.4), spot_direction=(0.0, -1.0, 0.0), cutoff=20.0),
            light((-2.0, 2.0, 2.0, 1.0), (0.15, 0.2, 0.3)),
        ],
    ),
    "cull_back": dict(objects=BOWL_OBJECTS, lights=BOWL_LIGHTS, cull_face="BACK", two_side=True),
    "cull_front": dict(objects=BOWL_OBJECTS, lights=BOWL_LIGHTS, cull_face="FRONT", two_side=True),
    "cull_front_and_back": dict(objects=BOWL_OBJECTS, lights=BOWL_LIGHTS, cull_face="FRONT_AND_BACK", two_side=True),
    "front_face_cw": dict(objects=BOWL_OBJECTS, lights=BOWL_LIGHTS, cull_face="BACK", front_face="CW", two_side=True),
    "normalize_off": dict(
        objects=[
            ("sphere", "sphere_short", BRASS, BRASS, translate_scale((-0.7, 0, 0), 0.6)),
            ("sphere2", "sphere", BLUE, BLUE, translate_scale((0.8, 0, 0), 0.6)),
        ],
        lights=[light((2.0, 3.0, 4.0, 1.0), (0.6, 0.6, 0.6))],
        normalize=False,
    ),
    "rescale_normal": dict(
        objects=[
            ("sphere", "sphere_short", BRASS, BRASS, translate_scale((-0.7, 0, 0), 0.6)),
            ("sphere2", "sphere", BLUE, BLUE, translate_scale((0.8, 0, 0), 0.6)),
        ],
        lights=[light((2.0, 3.0, 4.0, 1.0), (0.6, 0.6, 0.6))],
        normalize=False,
        rescale_normal=True,
    ),
    "back_alpha_cut": dict(objects=BACK_CUT_OBJECTS, lights=BOWL_LIGHTS, two_side=True, alpha_test=0.5),
    "front_alpha_cut": dict(objects=FRONT_CUT_OBJECTS, lights=BOWL_LIGHTS, two_side=True, alpha_test=0.5),
    "separate_specular_gouraud": dict(
        objects=[("sphere", "sphere_coarse", WHITE, WHITE, translate_scale((0, 0.3, 0), 1.6))],
        lights=[light((2.0, 4.0, 5.0, 1.0), (0.9, 0.9, 0.9))],
        color_control="SEPARATE_SPECULAR_COLOR",
    ),
}

CAMERA = dict(fovy_deg=40.0, near=1.0, far=30.0, eye=[0.0, 2.0, 6.0], center=[0.0, -0.2, 0.0], up=[0.0, 1.0, 0.0])
BACKGROUND = [0.1, 0.1, 0.15, 1.0]
GL_FACE = {"BACK": GL.GL_BACK, "FRONT": GL.GL_FRONT, "FRONT_AND_BACK": GL.GL_FRONT_AND_BACK}


def colmajor(m):
    return [f32(x) for x in np.asarray(m, dtype=np.float64).T.reshape(-1)]


def render(name, case, ctx_buf):
    GL.glViewport(0, 0, SIZE, SIZE)
    GL.glClearColor(*BACKGROUND)
    GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)
    GL.glEnable(GL.GL_DEPTH_TEST)
    GL.glDisable(GL.GL_DITHER)
    GL.glShadeModel(GL.GL_SMOOTH)
    GL.glMatrixMode(GL.GL_PROJECTION)
    GL.glLoadIdentity()
    GLU.gluPerspective(CAMERA["fovy_deg"], 1.0, CAMERA["near"], CAMERA["far"])
    projection = np.array(GL.glGetFloatv(GL.GL_PROJECTION_MATRIX), dtype=np.float32).reshape(4, 4).T
    GL.glMatrixMode(GL.GL_MODELVIEW)
    GL.glLoadIdentity()
    GLU.gluLookAt(*CAMERA["eye"], *CAMERA["center"], *CAMERA["up"])
    view = np.array(GL.glGetFloatv(GL.GL_MODELVIEW_MATRIX), dtype=np.float32).reshape(4, 4).T
    GL.glEnable(GL.GL_LIGHTING)
    ambient = [0.2, 0.2, 0.2, 1.0]
    GL.glLightModelfv(GL.GL_LIGHT_MODEL_AMBIENT, ambient)
    two_side = case.get("two_side", False)
    GL.glLightModeli(GL.GL_LIGHT_MODEL_TWO_SIDE, int(two_side))
    normalize = case.get("normalize", True)
    rescale = case.get("rescale_normal", False)
    (GL.glEnable if normalize else GL.glDisable)(GL.GL_NORMALIZE)
    (GL.glEnable if rescale else GL.glDisable)(GL.GL_RESCALE_NORMAL)
    cull = case.get("cull_face")
    if cull:
        GL.glEnable(GL.GL_CULL_FACE)
        GL.glCullFace(GL_FACE[cull])
    else:
        GL.glDisable(GL.GL_CULL_FACE)
    alpha_test = case.get("alpha_test")
    if alpha_test is not None:
        GL.glEnable(GL.GL_ALPHA_TEST)
        GL.glAlphaFunc(GL.GL_GEQUAL, alpha_test)
    else:
        GL.glDisable(GL.GL_ALPHA_TEST)
    color_control = "GL_" + case.get("color_control", "SINGLE_COLOR")
    GL.glLightModeli(GL.GL_LIGHT_MODEL_COLOR_CONTROL, getattr(GL, color_control))
    front = case.get("front_face", "CCW")
    GL.glFrontFace(GL.GL_CW if front == "CW" else GL.GL_CCW)
    for i in range(8):  # no light left on from the previous case
        GL.glDisable(GL.GL_LIGHT0 + i)
    lights = []
    for i, l in enumerate(case["lights"]):
        gl_light = GL.GL_LIGHT0 + i
        GL.glEnable(gl_light)
        GL.glLightfv(gl_light, GL.GL_AMBIENT, l["ambient"])
        GL.glLightfv(gl_light, GL.GL_DIFFUSE, l["diffuse"])
        GL.glLightfv(gl_light, GL.GL_SPECULAR, l["specular"])
        GL.glLightfv(gl_light, GL.GL_POSITION, l["position_given"])  # modelview = view
        GL.glLightfv(gl_light, GL.GL_SPOT_DIRECTION, l["spot_direction_given"])
        GL.glLightf(gl_light, GL.GL_SPOT_CUTOFF, l["spot_cutoff_deg"])
        GL.glLightf(gl_light, GL.GL_SPOT_EXPONENT, l["spot_exponent"])
        for k, pname in enumerate([GL.GL_CONSTANT_ATTENUATION, GL.GL_LINEAR_ATTENUATION, GL.GL_QUADRATIC_ATTENUATION]):
            GL.glLightf(gl_light, pname, l["attenuation"][k])
        out = dict(l)
        out["gl_light"] = "GL_LIGHT%d" % i
        out["position_world"] = [f32(x) for x in l["position_given"]]
        out["spot_direction_world"] = [f32(x) for x in l["spot_direction_given"]]
        out["position_eye"] = [f32(x) for x in GL.glGetLightfv(gl_light, GL.GL_POSITION)]
        out["spot_direction_eye"] = [f32(x) for x in GL.glGetLightfv(gl_light, GL.GL_SPOT_DIRECTION)]
        # What GL stored (it may have rejected a value).
        out["spot_cutoff_deg"] = f32(np.ravel(GL.glGetLightfv(gl_light, GL.GL_SPOT_CUTOFF))[0])
        out["spot_exponent"] = f32(np.ravel(GL.glGetLightfv(gl_light, GL.GL_SPOT_EXPONENT))[0])
        lights.append(out)
    objects = []
    for obj_name, mesh_key, front_mat, back_mat, model in case["objects"]:
        file_name, _ = MESHES[mesh_key]
        v, n, faces = read_back(mesh_key)
        for face, m in ((GL.GL_FRONT, front_mat), (GL.GL_BACK, back_mat)):
            GL.glMaterialfv(face, GL.GL_AMBIENT, m["ambient"])
            GL.glMaterialfv(face, GL.GL_DIFFUSE, m["diffuse"])
            GL.glMaterialfv(face, GL.GL_SPECULAR, m["specular"])
            GL.glMaterialfv(face, GL.GL_EMISSION, m["emission"])
            GL.glMaterialf(face, GL.GL_SHININESS, m["shininess"])
        model32 = np.float32(model)
        GL.glPushMatrix()
        GL.glMultMatrixf(model32.T.reshape(-1))
        modelview = np.array(GL.glGetFloatv(GL.GL_MODELVIEW_MATRIX), dtype=np.float32).reshape(4, 4).T
        GL.glBegin(GL.GL_TRIANGLES)
        for t in faces:
            for k in t:
                GL.glNormal3f(*n[k])
                GL.glVertex3f(*v[k])
        GL.glEnd()
        GL.glPopMatrix()
        objects.append({
            "name": obj_name,
            "mesh": "meshes/" + file_name,
            "material": {"front": front_mat, "back": back_mat},
            "model_matrix_colmajor": colmajor(model32),
            "modelview_matrix_colmajor": colmajor(modelview),
        })
    GL.glFinish()
    img = np.frombuffer(ctx_buf, dtype=np.float32).reshape(SIZE, SIZE, 4)[::-1]  # row 0 = top
    scene = {
        "scene": name,
        "renderer": "%s, %s" % (GL.glGetString(GL.GL_VERSION).decode(), GL.glGetString(GL.GL_RENDERER).decode()),
        "image": {"width": SIZE, "height": SIZE, "background_rgba": BACKGROUND},
        "camera": dict(CAMERA, aspect=1.0, projection_matrix_colmajor=colmajor(projection), view_matrix_colmajor=colmajor(view)),
        "shade_model": "SMOOTH",
        "provoking_vertex": "LAST",
        "normalize": normalize,
        "rescale_normal": rescale,
        "cull_face": cull,
        "front_face": front,
        "alpha_test": None if alpha_test is None else {"func": "GL_GEQUAL", "ref": alpha_test},
        "light_model": {"ambient": ambient, "local_viewer": False, "two_side": two_side, "color_control": color_control},
        "lights": lights,
        "objects": objects,
    }
    return scene, img


def write_png16(path, rgb):
    h, w, _ = rgb.shape
    data = np.round(np.clip(rgb, 0.0, 1.0) * 65535.0).astype(">u2")
    raw = b"".join(b"\x00" + data[y].tobytes() for y in range(h))

    def chunk(tag, body):
        return struct.pack(">I", len(body)) + tag + body + struct.pack(">I", zlib.crc32(tag + body) & 0xFFFFFFFF)

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n")
        f.write(chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 16, 2, 0, 0, 0)))
        f.write(chunk(b"IDAT", zlib.compress(raw, 9)))
        f.write(chunk(b"IEND", b""))


def main():
    for key, (file_name, mesh) in MESHES.items():
        write_obj(file_name, mesh)
    ctx = osmesa.OSMesaCreateContextExt(osmesa.OSMESA_RGBA, 24, 0, 0, None)
    buf = (GL.GLfloat * (SIZE * SIZE * 4))()
    assert osmesa.OSMesaMakeCurrent(ctx, buf, GL.GL_FLOAT, SIZE, SIZE)
    for name, case in CASES.items():
        scene, img = render(name, case, buf)
        d = os.path.join(HERE, name)
        os.makedirs(d, exist_ok=True)
        with open(os.path.join(d, "scene.json"), "w") as f:
            json.dump(scene, f, indent=1)
        write_png16(os.path.join(d, "render_rgb16.png"), img[:, :, :3])
        print(name, "mean", img[:, :, :3].mean(axis=(0, 1)))


main()
