#!/usr/bin/env python3
"""Mesa's own fixed-function OpenGL (OSMesa on llvmpipe, the rasterizer lavapipe shares) drawing
the floor of scenes/spotlight.toml: 128x128 cells (32,768 triangles), 1280x720, Gouraud with its
one spotlight, depth test; a frame is glClear + the draws + glFinish, no present. It bounds what
`illum view`'s spotlight frame can cost on this machine (docs/performance.md, viewer, session 13).
It also asks whether llvmpipe overlaps binning and rasterising when a frame's triangles are
flushed in parts (1, 2, 4, 8).

    LP_NUM_THREADS=2 /usr/bin/python3 benches/mesa/spotlight_floor.py [CELLS]

(needs `apt-get install libosmesa6` and `pip install PyOpenGL numpy`.)
"""
import ctypes, math, os, sys, time
os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")
import numpy as np
from OpenGL import GL as gl, GLU as glu, arrays, osmesa
W, H = 1280, 720
cells = int(sys.argv[1]) if len(sys.argv) > 1 else 128
ctx = osmesa.OSMesaCreateContextExt(osmesa.OSMESA_RGBA, 24, 0, 0, None)
buf = arrays.GLubyteArray.zeros((H, W, 4))
assert osmesa.OSMesaMakeCurrent(ctx, buf, gl.GL_UNSIGNED_BYTE, W, H)
n = cells + 1
xs = np.linspace(-4, 4, n, dtype=np.float32)
X, Z = np.meshgrid(xs, xs)
pos = np.stack([X, np.zeros_like(X), Z], -1).reshape(-1, 3).astype(np.float32)
nor = np.tile(np.array([0, 1, 0], np.float32), (pos.shape[0], 1))
a = (np.arange(cells)[:, None] * n + np.arange(cells)[None, :]).astype(np.uint32)
tris = np.stack([np.stack([a, a + n, a + n + 1], -1), np.stack([a, a + n + 1, a + 1], -1)], 2).reshape(-1, 3)
idx = tris.reshape(-1).astype(np.uint32)
vb, nb, ib = gl.glGenBuffers(3)
gl.glBindBuffer(gl.GL_ARRAY_BUFFER, vb); gl.glBufferData(gl.GL_ARRAY_BUFFER, pos.nbytes, pos, gl.GL_STATIC_DRAW)
gl.glVertexPointer(3, gl.GL_FLOAT, 0, None); gl.glEnableClientState(gl.GL_VERTEX_ARRAY)
gl.glBindBuffer(gl.GL_ARRAY_BUFFER, nb); gl.glBufferData(gl.GL_ARRAY_BUFFER, nor.nbytes, nor, gl.GL_STATIC_DRAW)
gl.glNormalPointer(gl.GL_FLOAT, 0, None); gl.glEnableClientState(gl.GL_NORMAL_ARRAY)
gl.glBindBuffer(gl.GL_ELEMENT_ARRAY_BUFFER, ib); gl.glBufferData(gl.GL_ELEMENT_ARRAY_BUFFER, idx.nbytes, idx, gl.GL_STATIC_DRAW)
gl.glViewport(0, 0, W, H)
gl.glMatrixMode(gl.GL_PROJECTION); gl.glLoadIdentity(); glu.gluPerspective(45, W / H, 1, 30)
gl.glEnable(gl.GL_DEPTH_TEST); gl.glShadeModel(gl.GL_SMOOTH); gl.glEnable(gl.GL_LIGHTING); gl.glEnable(gl.GL_LIGHT0)
gl.glLightModelfv(gl.GL_LIGHT_MODEL_AMBIENT, (0.1, 0.1, 0.1, 1))
gl.glMaterialfv(gl.GL_FRONT_AND_BACK, gl.GL_DIFFUSE, (0.8, 0.8, 0.8, 1))
gl.glMaterialfv(gl.GL_FRONT_AND_BACK, gl.GL_SPECULAR, (0.3, 0.3, 0.3, 1))
gl.glMaterialf(gl.GL_FRONT_AND_BACK, gl.GL_SHININESS, 20)
gl.glClearColor(0.1, 0.1, 0.15, 1)
def frame(parts, yaw):
    gl.glMatrixMode(gl.GL_MODELVIEW); gl.glLoadIdentity()
    e = (7 * math.sin(yaw), 5, 7 * math.cos(yaw))
    glu.gluLookAt(*e, 0, 0, 0, 0, 1, 0)
    gl.glLightfv(gl.GL_LIGHT0, gl.GL_POSITION, (1, 3, 1, 1))
    gl.glLightfv(gl.GL_LIGHT0, gl.GL_SPOT_DIRECTION, (-0.4, -1, -0.5))
    gl.glLightf(gl.GL_LIGHT0, gl.GL_SPOT_CUTOFF, 30); gl.glLightf(gl.GL_LIGHT0, gl.GL_SPOT_EXPONENT, 8)
    gl.glClear(gl.GL_COLOR_BUFFER_BIT | gl.GL_DEPTH_BUFFER_BIT)
    count = idx.size // parts // 3 * 3
    for p in range(parts):
        first = p * count
        c = idx.size - first if p == parts - 1 else count
        gl.glDrawElements(gl.GL_TRIANGLES, c, gl.GL_UNSIGNED_INT, ctypes.c_void_p(first * 4))
        if parts > 1:
            gl.glFlush()
    gl.glFinish()
res = {}
for rnd in range(int(os.environ.get("ROUNDS", "3"))):
    for parts in (1, 2, 4, 8):
        t = []
        for k in range(30):
            t0 = time.perf_counter(); frame(parts, math.radians(k)); t.append(time.perf_counter() - t0)
        t.sort()
        res.setdefault(parts, []).append((t[0] * 1e3, t[len(t) // 2] * 1e3))
for parts, v in res.items():
    print(f"cells {cells} parts {parts}: fastest " + ", ".join(f"{a:.1f}" for a, _ in v) + " ms; medians " + ", ".join(f"{b:.1f}" for _, b in v) + " ms")
