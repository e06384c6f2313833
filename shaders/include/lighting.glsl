// OpenGL 2.1 §2.14.1 lighting in eye space, shared by local.vert (Gouraud, flat) and
// local.frag (per-pixel Phong). Spliced in by build.rs; feature blocks are chosen with
// naga defines: SPOT (OpenGL's cone, and glTF's smooth one as an extension), ATTENUATION,
// SPECULAR (+ LOCAL_VIEWER, PHONG_SPECULAR), TWO_SIDED, SEPARATE_SPECULAR
// (GL_SEPARATE_SPECULAR_COLOR: the specular sum kept apart, see texture.glsl), VERTEX_COLOR
// (GL_COLOR_MATERIAL: the vertex colour replaces the material term pc.color_material picks).
// The f64 reference is src/shading.rs; the conventions (0^0 = 1, zero vectors for degenerate
// directions, the attenuation floor) are documented there.

struct Light {
    vec4 position;  // eye space; w = 0: unit direction towards the light, else the light is at
                    // xyz / w (w = 1 but for lights beyond 1e30)
    vec4 ambient;
    vec4 diffuse;
    vec4 specular;
    vec4 spot;      // xyz: unit spot direction (eye space); w: cos(cutoff), -2 without a cone
    vec4 params;    // xyz: constant, linear, quadratic attenuation; w: spot exponent, or
                    // -1/(cos inner - cos outer) for glTF's smooth falloff (see below)
};

struct Material {
    vec4 ambient;   // rgb
    vec4 diffuse;   // rgb, a: alpha
    vec4 specular;  // rgb, a: shininess
    vec4 emission;  // rgb
};

struct Object {
    mat4 modelview;
    mat4 mvp;            // model -> Vulkan clip space (GL projection with the y/z correction)
    mat4 normal_matrix;  // upper 3x3: inverse transpose of the modelview, rescaled; [3][3]: 1 to
                         // normalise the normal (GL_NORMALIZE), 0 to light with it as it is
    Material front;
    Material back;
    uvec4 lights;        // x: the object's first light in lights[] (the run its draws push
                         // as pc.first_light, or parts of it: src/raster/light_reach.rs,
                         // cluster_lights.rs); y: with PRELIT, its first vertex in lit[]
                         // (prelit.glsl)
};

// 170 lights of 96 bytes fit the 16 KiB every Vulkan device allows (src/raster/prelit.rs).
const uint MAX_UNIFORM_LIGHTS = 170u;
#ifdef UNIFORM_DATA
// The compute lighting pass (light_vertices.comp) reads its one object and that object's
// lights from uniform buffers: lavapipe loads uniform data once for a batch of invocations,
// storage buffer data once per invocation (in the pass, 5x slower with storage buffers).
layout(std140, set = 0, binding = 0) uniform Lights {
    Light lights[MAX_UNIFORM_LIGHTS];
};

layout(std140, set = 0, binding = 1) uniform Objects {
    Object objects[1];
};
#else
#ifdef UNIFORM_LIGHTS
// Phong's lights, per pixel, from a uniform block for the same reason (a Phong frame with 8
// lights 2x faster, with 64 3x): the window of MAX_UNIFORM_LIGHTS rows that the draw binds at
// its run's first row (a dynamic offset; src/raster/renderer.rs), so its lights are
// lights[0] on.
layout(std140, set = 0, binding = 3) uniform DrawLights {
    Light lights[MAX_UNIFORM_LIGHTS];
};
#else
layout(std430, set = 0, binding = 0) readonly buffer Lights {
    Light lights[];
};
#endif

layout(std430, set = 0, binding = 1) readonly buffer Objects {
    Object objects[];
};
#endif

layout(push_constant) uniform Push {
    vec4 global_ambient;  // rgb
    uint object_index;
    uint light_count;     // lights that can reach this draw's pixels, from first_light on
    uint clamp_color;     // 1: clamp to [0, 1] as OpenGL does
    uint texture_env;     // with TEXTURE: 0 MODULATE, 1 REPLACE, 2 DECAL
    float alpha_cutoff;   // with TEXTURE, OPACITY or VERTEX_COLOR: fragments with alpha below
                          // it are discarded; -1: none
    uint color_material;  // with VERTEX_COLOR: bits 0-2 the glColorMaterial mode (0 ambient and
                          // diffuse, 1 diffuse, 2 ambient, 3 specular, 4 emission); bit 3: the
                          // front material tracks the colour, bit 4: the back one
    uint first_light;     // the draw's first light in lights[]: the object's run, or the
                          // run of its cluster's lights (src/raster/cluster_lights.rs)
} pc;

const float MIN_ATTENUATION_DENOMINATOR = 1e-30;
const float FLT_MAX = 3.40282347e38;
const float FLT_MIN_NORMAL = 1.17549435e-38;
// HDR colours are held below this: far from f32's 3.4e38, so that interpolating them (which
// scales by 1/w and the triangle's size) cannot overflow either.
const float HDR_MAX = 1.0e30;

vec3 safe_normalize(vec3 v) {
    float len2 = dot(v, v);
    if (len2 > 0.0 && len2 < 3.0e38) {
        return v * inversesqrt(len2);
    }
    return vec3(0.0);
}

// base^e for base >= 0 with 0^0 = 1.
float power(float base, float e) {
    if (e == 0.0) {
        return 1.0;
    }
    if (base > 0.0) {
        return pow(base, e);
    }
    return 0.0;
}

#ifdef SEPARATE_SPECULAR
// The secondary colour of the last shade() call: its specular sum, not included in its result.
vec3 secondary_color;
#endif

#ifdef VERTEX_COLOR
// OpenGL's current colour at this vertex (or, per pixel, interpolated): set before shade().
vec4 vertex_color;

// glColorMaterial: `m` (the back material when `back`) with the chosen term replaced.
Material color_material(Material m, bool back) {
    uint cm = pc.color_material;
    if ((cm & (back ? 16u : 8u)) == 0u) {
        return m;
    }
    uint mode = cm & 7u;
    if (mode == 0u || mode == 2u) {
        m.ambient.rgb = vertex_color.rgb;
    }
    if (mode <= 1u) {
        m.diffuse = vertex_color;  // the diffuse alpha too: OpenGL's lit alpha
    }
    if (mode == 3u) {
        m.specular.rgb = vertex_color.rgb;  // .a stays the shininess
    }
    if (mode == 4u) {
        m.emission.rgb = vertex_color.rgb;
    }
    return m;
}
#endif

vec4 shade(vec3 p, vec3 normal, bool front_facing) {
    uint index = pc.object_index;
#ifdef SEPARATE_SPECULAR
    secondary_color = vec3(0.0);
#endif
    Material m = objects[index].front;
    vec3 n = objects[index].normal_matrix[3][3] != 0.0 ? safe_normalize(normal) : normal;
    bool back = false;
#ifdef TWO_SIDED
    if (!front_facing) {
        m = objects[index].back;
        n = -n;
        back = true;
    }
#endif
#ifdef VERTEX_COLOR
    m = color_material(m, back);
#endif
    vec3 c = m.emission.rgb + m.ambient.rgb * pc.global_ambient.rgb;
#ifdef SPECULAR
#ifdef LOCAL_VIEWER
    vec3 v = safe_normalize(-p);
#else
    vec3 v = vec3(0.0, 0.0, 1.0);
#endif
#endif
#ifdef UNIFORM_LIGHTS
    uint first_light = 0u;
#else
    uint first_light = pc.first_light;
#endif
    for (uint i = first_light; i < first_light + pc.light_count; i++) {
        vec4 position = lights[i].position;
        vec3 l = position.xyz;
        float factor = 1.0;
        if (position.w != 0.0) {
            // w = 1 but for lights beyond 1e30, sent as their homogeneous position scaled to a
            // largest coordinate of 1 (src/raster/gpu_scene.rs); then d = |xyz - p·w| / w.
            vec3 to_light = position.xyz - p * position.w;
            float len2 = dot(to_light, to_light);
            float d = 0.0;
            l = vec3(0.0);
            if (len2 >= FLT_MIN_NORMAL && len2 <= FLT_MAX) {
                d = sqrt(len2);
                l = to_light / d;
            } else {
                // The square leaves f32's range: measure the vector scaled to a largest
                // component of 1.
                float s = max(max(abs(to_light.x), abs(to_light.y)), abs(to_light.z));
                if (s > 0.0 && s <= FLT_MAX) {
                    vec3 u = to_light / s;
                    float lu = length(u);
                    l = u / lu;
                    d = s * lu;
                }
            }
            // Held finite, so that a zero attenuation coefficient times it stays zero.
            d = min(d / position.w, FLT_MAX);
#ifdef ATTENUATION
            vec4 k = lights[i].params;
            factor = 1.0 / max(k.x + k.y * d + k.z * d * d, MIN_ATTENUATION_DENOMINATOR);
#endif
        }
#ifdef SPOT
        // OpenGL applies the cone whatever w: a directional light's is tested on its direction.
        vec4 spot = lights[i].spot;
        float cos_angle = dot(-l, spot.xyz);
        float e = lights[i].params.w;
        if (e >= 0.0) {
            factor *= cos_angle >= spot.w ? power(max(cos_angle, 0.0), e) : 0.0;
        } else {
            // Extension beyond OpenGL 2.1: KHR_lights_punctual's smooth cone, t^2 with
            // t = clamp((cos angle - cos outer) / (cos inner - cos outer), 0, 1); spot.w is
            // cos outer and -e the reciprocal. The branch is uniform over a draw, and only the
            // SPOT variants carry it.
            float t = clamp((cos_angle - spot.w) * -e, 0.0, 1.0);
            factor *= t * t;
        }
#endif
        float n_dot_l = dot(n, l);
        vec3 term = m.ambient.rgb * lights[i].ambient.rgb
            + max(n_dot_l, 0.0) * m.diffuse.rgb * lights[i].diffuse.rgb;
#ifdef SPECULAR
        if (n_dot_l > 0.0) {
#ifdef PHONG_SPECULAR
            float base = dot(2.0 * n_dot_l * n - l, v);
#else
            float base = dot(n, safe_normalize(l + v));
#endif
            vec3 specular = power(max(base, 0.0), m.specular.a) * m.specular.rgb
                * lights[i].specular.rgb;
#ifdef SEPARATE_SPECULAR
            secondary_color += factor * specular;
#else
            term += specular;
#endif
        }
#endif
        c += factor * term;
    }
    return vec4(c, m.diffuse.a);
}

// OpenGL's clamp to [0, 1]; in HDR, huge sums are held at HDR_MAX so that no Inf reaches an
// image.
vec4 finish(vec4 c) {
    if (pc.clamp_color != 0u) {
        return clamp(c, vec4(0.0), vec4(1.0));
    }
    return min(c, vec4(HDR_MAX));
}
