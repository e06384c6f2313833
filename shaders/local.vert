#version 450
// Vertex stage of the local model. Modes (one define each): GOURAUD and FLAT light every
// vertex (FLAT passes the provoking vertex's colour unchanged), FLAT_FACE lights at the
// triangle's centroid with the face normal (both supplied per corner), PHONG_SHADING passes
// eye position and normal on for per-pixel lighting, UNLIT passes the front diffuse colour
// (UNLIT_FLAT the provoking vertex's, for flat shading with lighting off).
// With TWO_SIDED the front and back colours are both computed, as OpenGL does, and the
// fragment stage picks one by window-space winding. Without it there is no back colour
// (OpenGL then lights back faces like front faces). TEXTURE passes the texture coordinates
// on, OPACITY the opacity texture's own (after its own texture matrix); SEPARATE_SPECULAR
// passes the clamped specular sum (the secondary colour) apart from the primary colour, for
// the fragment stage to add after texturing. VERTEX_COLOR reads a colour per
// vertex: lit through GL_COLOR_MATERIAL (PHONG_SHADING passes it on to light per pixel), or
// shown as it is when UNLIT, as OpenGL shows the current colour with lighting off.
// PRELIT (GOURAUD only) reads the colours light_vertices.comp lit for this vertex instead of
// lighting it here.

#include "lighting.glsl"
#ifdef PRELIT
#include "prelit.glsl"

layout(std430, set = 0, binding = 2) readonly buffer Lit {
    vec4 lit[];
};
#endif

layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
#ifdef FLAT_FACE
layout(location = 2) in vec3 a_centroid;
#endif
#ifdef TEXTURE
layout(location = 3) in vec2 a_uv;
layout(location = 4) out vec2 v_uv;
#endif
#ifdef OPACITY
layout(location = 5) in vec2 a_opacity_uv;
layout(location = 8) out vec2 v_opacity_uv;
#endif
#ifdef VERTEX_COLOR
layout(location = 4) in vec4 a_color;
#ifdef PHONG_SHADING
layout(location = 7) out vec4 v_color;
#endif
#endif

#ifdef PHONG_SHADING
layout(location = 0) out vec3 v_position;
layout(location = 1) out vec3 v_normal;
#else
#if defined(FLAT) || defined(FLAT_FACE) || defined(UNLIT_FLAT)
layout(location = 0) flat out vec4 v_front;
#ifdef TWO_SIDED
layout(location = 1) flat out vec4 v_back;
#endif
#else
layout(location = 0) out vec4 v_front;
#ifdef TWO_SIDED
layout(location = 1) out vec4 v_back;
#endif
#endif
#ifdef AOV
layout(location = 2) out vec3 v_position;
layout(location = 3) out vec3 v_normal;
#endif
#ifdef SEPARATE_SPECULAR
#if defined(FLAT) || defined(FLAT_FACE)
layout(location = 5) flat out vec3 v_front_secondary;
#ifdef TWO_SIDED
layout(location = 6) flat out vec3 v_back_secondary;
#endif
#else
layout(location = 5) out vec3 v_front_secondary;
#ifdef TWO_SIDED
layout(location = 6) out vec3 v_back_secondary;
#endif
#endif
#endif
#endif

void main() {
    uint index = pc.object_index;
    vec4 model = vec4(a_position, 1.0);
    gl_Position = objects[index].mvp * model;
    vec3 p = (objects[index].modelview * model).xyz;
    vec3 n = mat3(objects[index].normal_matrix) * a_normal;
#ifdef TEXTURE
    v_uv = a_uv;
#endif
#ifdef OPACITY
    v_opacity_uv = a_opacity_uv;
#endif
#ifdef VERTEX_COLOR
    vertex_color = a_color;
#endif
#ifdef PHONG_SHADING
    v_position = p;
    v_normal = n;
#ifdef VERTEX_COLOR
    v_color = a_color;
#endif
#else
#ifdef AOV
    v_position = p;
    v_normal = n;
#endif
#ifdef FLAT_FACE
    vec3 shade_point = (objects[index].modelview * vec4(a_centroid, 1.0)).xyz;
#else
    vec3 shade_point = p;
#endif
#if defined(UNLIT) || defined(UNLIT_FLAT)
#ifdef VERTEX_COLOR
    v_front = finish(a_color);
#else
    v_front = finish(objects[index].front.diffuse);
#endif
#elif defined(PRELIT)
    uint at = (objects[index].lights.y + uint(gl_VertexIndex)) * LIT_STRIDE;
    v_front = lit[at + LIT_FRONT];
#ifdef SEPARATE_SPECULAR
    v_front_secondary = lit[at + LIT_FRONT_SECONDARY].rgb;
#endif
#ifdef TWO_SIDED
    v_back = lit[at + LIT_BACK];
#ifdef SEPARATE_SPECULAR
    v_back_secondary = lit[at + LIT_BACK_SECONDARY].rgb;
#endif
#endif
#else
    v_front = finish(shade(shade_point, n, true));
#ifdef SEPARATE_SPECULAR
    v_front_secondary = finish(vec4(secondary_color, 0.0)).rgb;
#endif
#ifdef TWO_SIDED
    v_back = finish(shade(shade_point, n, false));
#ifdef SEPARATE_SPECULAR
    v_back_secondary = finish(vec4(secondary_color, 0.0)).rgb;
#endif
#endif
#endif
#endif
}
