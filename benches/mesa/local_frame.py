#!/usr/bin/env python3
"""Mesa's own fixed-function OpenGL (OSMesa, llvmpipe) on the frame of `benches/raster.rs`,
so that the local renderer's `frame_gouraud` figures can be set beside it on the machine at
hand: a 1920x1080 frame of the same UV sphere (`scene::primitives::uv_sphere(n, n, 1)`, 2n²
triangles), brass, the same golden-angle point lights (diffuse and specular 1/L each, world
space), GL_SMOOTH, GL_NORMALIZE, depth test, the camera of `tests/common::lit_sphere`.

Fixed-function GL has 8 lights and no per-pixel lighting, so it is measured for Gouraud with
1 and 8 lights; illum's Phong and its 64 lights have no Mesa column.

A frame is glClear + one glDrawElements from vertex buffer objects (uploaded once, as illum's
buffers are) + glFinish, with face culling off (what a GL program draws by default) and, for
comparison, `cull` rows with GL_CULL_FACE(GL_BACK) (what illum's hidden-face culling
amounts to for this closed sphere). Fastest of 5 after one warm-up frame.

Set-up (Debian 12): `apt-get install libosmesa6 python3-opengl python3-numpy`, then
    LP_NUM_THREADS=2 /usr/bin/python3 benches/mesa/local_frame.py [TRIANGLES...]
(the system Python: PyOpenGL is a Debian package). It prints one line per case.
"""

import math
import os
import sys
import time

os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")

import numpy as np  # noqa: E402
from OpenGL import GL as gl  # noqa: E402
from OpenGL import GLU as glu  # noqa: E402
from OpenGL import arrays, osmesa  # noqa: E402

W, H = 1920, 1080
FRAMES = 5
BRASS = {
    "ambient": (0.329412, 0.223529, 0.027451, 1.0),
    "diffuse": (0.780392, 0.568627, 0.113725, 1.0),
    "specular": (0.992157, 0.941176, 0.807843, 1.0),
    "shininess": 27.8974,
}


def uv_sphere(n):
    """Positions (= normals) and triangles of `uv_sphere(n, n, 1)`: the same vertex and
    triangle order as illum's (float32; the trigonometry in float64)."""
    i = np.arange(n + 1, dtype=np.float64)[:, None]
    j = np.arange(n + 1)[None, :]
    theta = math.pi * i / n
    phi = 2 * math.pi * (j % n) / n
    st, ct = np.sin(theta), np.cos(theta)
    p = np.stack(np.broadcast_arrays(st * np.cos(phi), ct, -st * np.sin(phi)), axis=-1)
    p[np.abs(p) < 1e-12] = 0.0
    p[0, :] = (0.0, 1.0, 0.0)
    p[n, :] = (0.0, -1.0, 0.0)
    ring = n + 1
    a = (np.arange(n)[:, None] * ring + np.arange(n)[None, :]).astype(np.uint32)
    b = a + ring
    lower = np.stack([a, b, b + 1], axis=-1)[:-1].reshape(-1, 3)
    upper = np.stack([a, b + 1, a + 1], axis=-1)[1:].reshape(-1, 3)
    # illum interleaves the two per quad; the order matters little to GL, keep it close.
    tris = np.concatenate([lower, upper])
    return p.reshape(-1, 3).astype(np.float32), tris.astype(np.uint32)


def lights(count):
    """The benchmark's lights: golden-angle spread around the sphere, 4 units out, +z."""
    out = []
    for k in range(count):
        a = np.float32(k * 2.399963)
        y = 1.0 - 2.0 * (k + 0.5) / count
        r = math.sqrt(1.0 - y * y)
        pos = (4 * r * math.cos(a), 4 * y, 4 * r * abs(math.sin(a)) + 1.0, 1.0)
        out.append((pos, 1.0 / count))
    return out


def set_camera():
    """The frame's viewport, background, depth test and the camera of `lit_sphere`."""
    gl.glViewport(0, 0, W, H)
    gl.glClearColor(0.1, 0.1, 0.15, 1.0)
    gl.glEnable(gl.GL_DEPTH_TEST)
    gl.glMatrixMode(gl.GL_PROJECTION)
    gl.glLoadIdentity()
    glu.gluPerspective(30.0, W / H, 1.0, 20.0)
    gl.glMatrixMode(gl.GL_MODELVIEW)
    gl.glLoadIdentity()
    glu.gluLookAt(0, 0, 5, 0, 0, 0, 0, 1, 0)


def draw_ms(positions, tris):
    """Uploads the sphere into vertex buffer objects and times glClear + glDrawElements +
    glFinish: the fastest of FRAMES after one warm-up frame, ms."""
    vbo, ibo = gl.glGenBuffers(2)
    gl.glBindBuffer(gl.GL_ARRAY_BUFFER, vbo)
    gl.glBufferData(gl.GL_ARRAY_BUFFER, positions.nbytes, positions, gl.GL_STATIC_DRAW)
    gl.glBindBuffer(gl.GL_ELEMENT_ARRAY_BUFFER, ibo)
    gl.glBufferData(gl.GL_ELEMENT_ARRAY_BUFFER, tris.nbytes, tris, gl.GL_STATIC_DRAW)
    gl.glEnableClientState(gl.GL_VERTEX_ARRAY)
    gl.glEnableClientState(gl.GL_NORMAL_ARRAY)
    gl.glVertexPointer(3, gl.GL_FLOAT, 0, None)
    gl.glNormalPointer(gl.GL_FLOAT, 0, None)  # unit sphere: the position is the normal
    best = float("inf")
    for f in range(FRAMES + 1):
        t = time.perf_counter()
        gl.glClear(gl.GL_COLOR_BUFFER_BIT | gl.GL_DEPTH_BUFFER_BIT)
        gl.glDrawElements(gl.GL_TRIANGLES, tris.size, gl.GL_UNSIGNED_INT, None)
        gl.glFinish()
        if f > 0:
            best = min(best, (time.perf_counter() - t) * 1e3)
    gl.glDeleteBuffers(2, [vbo, ibo])
    return best


def sphere_for(triangles):
    """The UV sphere of about `triangles` triangles, as the bench sizes it."""
    return uv_sphere(round(math.sqrt(triangles / 2)))


def frame_ms(triangles, light_count, cull):
    positions, tris = sphere_for(triangles)
    set_camera()
    gl.glShadeModel(gl.GL_SMOOTH)
    gl.glEnable(gl.GL_NORMALIZE)
    gl.glEnable(gl.GL_LIGHTING)
    (gl.glEnable if cull else gl.glDisable)(gl.GL_CULL_FACE)
    gl.glLightModelfv(gl.GL_LIGHT_MODEL_AMBIENT, (0.2, 0.2, 0.2, 1.0))
    for k in range(8):
        gl.glDisable(gl.GL_LIGHT0 + k)
    for k, (pos, c) in enumerate(lights(light_count)):
        light = gl.GL_LIGHT0 + k
        gl.glEnable(light)
        gl.glLightfv(light, gl.GL_POSITION, pos)
        gl.glLightfv(light, gl.GL_AMBIENT, (0, 0, 0, 1))
        gl.glLightfv(light, gl.GL_DIFFUSE, (c, c, c, 1))
        gl.glLightfv(light, gl.GL_SPECULAR, (c, c, c, 1))
    for key in ("ambient", "diffuse", "specular"):
        gl.glMaterialfv(gl.GL_FRONT_AND_BACK, getattr(gl, "GL_" + key.upper()), BRASS[key])
    gl.glMaterialf(gl.GL_FRONT_AND_BACK, gl.GL_SHININESS, BRASS["shininess"])
    return draw_ms(positions, tris)


def lit_fraction(buf):
    """Share of pixels that are not the background: the sphere was drawn."""
    rgb = np.asarray(buf)[:, :, :3].astype(np.int32)
    return float(np.mean(np.abs(rgb - (26, 26, 38)).sum(axis=-1) > 3))


def make_context():
    """An OSMesa context drawing into a W x H RGBA buffer (returned with it); prints the
    renderer."""
    ctx = osmesa.OSMesaCreateContextExt(osmesa.OSMESA_RGBA, 24, 0, 0, None)
    buf = arrays.GLubyteArray.zeros((H, W, 4))
    assert osmesa.OSMesaMakeCurrent(ctx, buf, gl.GL_UNSIGNED_BYTE, W, H)
    print(f"renderer: {gl.glGetString(gl.GL_RENDERER).decode()}, "
          f"LP_NUM_THREADS={os.environ.get('LP_NUM_THREADS', 'unset')}")
    return ctx, buf


def main():
    sizes = [int(a) for a in sys.argv[1:]] or [100_000, 1_000_000]
    ctx, buf = make_context()
    for triangles in sizes:
        for light_count in (1, 8):
            for cull in (False, True):
                ms = frame_ms(triangles, light_count, cull)
                label = "cull" if cull else "no cull"
                print(f"mesa gouraud {triangles} triangles, {light_count} lights, {label}: "
                      f"{ms:.1f} ms (sphere on {lit_fraction(buf):.1%} of the image)")
    osmesa.OSMesaDestroyContext(ctx)


if __name__ == "__main__":
    main()
