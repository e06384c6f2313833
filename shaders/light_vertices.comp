#version 450
// Per-vertex lighting of a Gouraud object as a compute pass (the PRELIT variants): the same
// shade() and finish() as local.vert, front and back, with the secondary colour, written to
// lit[] (see prelit.glsl) for the draw's vertex stage to read. lavapipe runs a dispatch on
// all its threads, a draw's vertex stage on the submitting thread alone.
// Vertices are local.vert's plain layout: position then normal, six floats. The object and
// its lights come in uniform buffers (objects[0], its lights from lights[0] on: see
// lighting.glsl), the vertices and lit[] in storage buffers, all in one set per object.

#define UNIFORM_DATA
#include "lighting.glsl"
#include "prelit.glsl"

layout(local_size_x = 64) in;

layout(std430, set = 0, binding = 2) buffer Lit {
    vec4 lit[];
};

layout(std430, set = 0, binding = 3) readonly buffer Vertices {
    float vertex_words[];
};

void main() {
    uint index = pc.object_index;
    uint v = gl_GlobalInvocationID.x;
    // The buffer holds the vertices the draw uses, at most the mesh's (the dispatch's size).
    if (v >= uint(vertex_words.length()) / 6u) {
        return;
    }
    uint w = v * 6u;
    vec4 model = vec4(vertex_words[w], vertex_words[w + 1u], vertex_words[w + 2u], 1.0);
    vec3 a_normal = vec3(vertex_words[w + 3u], vertex_words[w + 4u], vertex_words[w + 5u]);
    // As local.vert computes them.
    vec3 p = (objects[index].modelview * model).xyz;
    vec3 n = mat3(objects[index].normal_matrix) * a_normal;
    uint at = (objects[index].lights.y + v) * LIT_STRIDE;
    lit[at + LIT_FRONT] = finish(shade(p, n, true));
#ifdef SEPARATE_SPECULAR
    lit[at + LIT_FRONT_SECONDARY] = vec4(finish(vec4(secondary_color, 0.0)).rgb, 0.0);
#endif
#ifdef TWO_SIDED
    lit[at + LIT_BACK] = finish(shade(p, n, false));
#ifdef SEPARATE_SPECULAR
    lit[at + LIT_BACK_SECONDARY] = vec4(finish(vec4(secondary_color, 0.0)).rgb, 0.0);
#endif
#endif
}
