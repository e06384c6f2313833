#!/usr/bin/env python3
"""Mesa's OpenGL with GLSL shaders (OSMesa, llvmpipe) on the frames of `benches/raster.rs`
that fixed-function GL cannot draw: 64 lights, and lighting per pixel. The same 1920x1080
frame as `local_frame.py` (the UV sphere, brass, the golden-angle point lights with diffuse and
specular 1/L, the camera of `tests/common::lit_sphere`), lit by OpenGL 2.1's equation written
as a GLSL 1.20 program: per vertex (Gouraud, as GL_SMOOTH interpolates it) or per pixel (Phong,
the interpolated normal normalised), ambient + diffuse + Blinn specular with the infinite
viewer, every light evaluated wherever the program runs (what a hand-written GL program does).
GL_CULL_FACE(GL_BACK) is on, as illum culls the faces a closed mesh hides.

A frame is glClear + one glDrawElements from vertex buffer objects + glFinish, no
glReadPixels (illum's like-for-like bench is `frame_gouraud_on_gpu`; its Phong frames also copy
the image to the host, about 3 ms of theirs). Fastest of 5 after one warm-up frame.

Set-up (Debian 12): `apt-get install libosmesa6 python3-opengl python3-numpy`, then
    LP_NUM_THREADS=2 /usr/bin/python3 benches/mesa/glsl_frame.py [TRIANGLES...]
It prints one line per case, with the share of the image the sphere covers and its mean
colour, so that a shader that failed to light anything shows.
"""

import os
import sys

os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")

import numpy as np  # noqa: E402
from OpenGL import GL as gl  # noqa: E402
from OpenGL import osmesa  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from local_frame import (  # noqa: E402
    BRASS,
    draw_ms,
    lights,
    lit_fraction,
    make_context,
    set_camera,
    sphere_for,
)

MAX_LIGHTS = 64

LIGHTING = """
uniform int light_count;
uniform vec4 light_position[%(n)d];  // eye space
uniform vec3 light_color[%(n)d];     // diffuse = specular
uniform vec3 global_ambient;
uniform vec3 m_ambient, m_diffuse, m_specular;
uniform float shininess;

vec3 shade(vec3 p, vec3 n) {
    vec3 c = m_ambient * global_ambient;
    vec3 v = vec3(0.0, 0.0, 1.0);
    for (int i = 0; i < light_count; i++) {
        vec3 l = normalize(light_position[i].xyz - p);
        float n_dot_l = dot(n, l);
        c += max(n_dot_l, 0.0) * m_diffuse * light_color[i];
        if (n_dot_l > 0.0) {
            float s = max(dot(n, normalize(l + v)), 0.0);
            c += pow(s, shininess) * m_specular * light_color[i];
        }
    }
    return clamp(c, 0.0, 1.0);
}
""" % {"n": MAX_LIGHTS}

SHADERS = {
    "gouraud": (
        "#version 120\n" + LIGHTING + """
varying vec3 color;
void main() {
    vec3 p = (gl_ModelViewMatrix * gl_Vertex).xyz;
    color = shade(p, normalize(gl_NormalMatrix * gl_Normal));
    gl_Position = ftransform();
}""",
        """#version 120
varying vec3 color;
void main() { gl_FragColor = vec4(color, 1.0); }""",
    ),
    "phong": (
        """#version 120
varying vec3 position, normal;
void main() {
    position = (gl_ModelViewMatrix * gl_Vertex).xyz;
    normal = gl_NormalMatrix * gl_Normal;
    gl_Position = ftransform();
}""",
        "#version 120\n" + LIGHTING + """
varying vec3 position, normal;
void main() { gl_FragColor = vec4(shade(position, normalize(normal)), 1.0); }""",
    ),
}


def program(shading):
    vs, fs = SHADERS[shading]
    p = gl.glCreateProgram()
    for kind, src in ((gl.GL_VERTEX_SHADER, vs), (gl.GL_FRAGMENT_SHADER, fs)):
        s = gl.glCreateShader(kind)
        gl.glShaderSource(s, src)
        gl.glCompileShader(s)
        if not gl.glGetShaderiv(s, gl.GL_COMPILE_STATUS):
            sys.exit(f"{shading}: {gl.glGetShaderInfoLog(s).decode()}")
        gl.glAttachShader(p, s)
    gl.glLinkProgram(p)
    if not gl.glGetProgramiv(p, gl.GL_LINK_STATUS):
        sys.exit(f"{shading}: {gl.glGetProgramInfoLog(p).decode()}")
    return p


def frame_ms(triangles, shading, light_count):
    positions, tris = sphere_for(triangles)
    set_camera()
    gl.glEnable(gl.GL_CULL_FACE)
    p = program(shading)
    gl.glUseProgram(p)
    u = lambda name: gl.glGetUniformLocation(p, name)  # noqa: E731
    gl.glUniform1i(u("light_count"), light_count)
    # The camera only moves along +z: world to eye is a translation by -5.
    eye = [(x, y, z - 5.0, 1.0) for (x, y, z, _), _ in lights(light_count)]
    color = [(c, c, c) for _, c in lights(light_count)]
    gl.glUniform4fv(u("light_position"), light_count, np.array(eye, np.float32))
    gl.glUniform3fv(u("light_color"), light_count, np.array(color, np.float32))
    gl.glUniform3f(u("global_ambient"), 0.2, 0.2, 0.2)
    for key in ("ambient", "diffuse", "specular"):
        gl.glUniform3f(u("m_" + key), *BRASS[key][:3])
    gl.glUniform1f(u("shininess"), BRASS["shininess"])
    best = draw_ms(positions, tris)
    gl.glUseProgram(0)
    gl.glDeleteProgram(p)
    return best


def mean_color(buf):
    rgb = np.asarray(buf)[:, :, :3].astype(np.int32)
    lit = np.abs(rgb - (26, 26, 38)).sum(axis=-1) > 3
    return tuple(int(x) for x in rgb[lit].mean(axis=0))


def main():
    sizes = [int(a) for a in sys.argv[1:]] or [100_000, 1_000_000]
    ctx, buf = make_context()
    for shading in ("gouraud", "phong"):
        for triangles in sizes:
            for light_count in (1, 8, 64):
                ms = frame_ms(triangles, shading, light_count)
                print(f"mesa glsl {shading} {triangles} triangles, {light_count} lights, cull: "
                      f"{ms:.1f} ms (sphere on {lit_fraction(buf):.1%} of the image, "
                      f"mean colour {mean_color(buf)})")
    osmesa.OSMesaDestroyContext(ctx)


if __name__ == "__main__":
    main()
