// OpenGL 2.1's texture environment (§3.13, table 3.22, RGBA textures) for the fragment stage:
// the diffuse texture of set 1 (a sampled image and its sampler, separate: naga takes no
// combined sampler2D), applied to the primary colour with pc.texture_env. Only variants with
// TEXTURE include this; an untextured object binds no set 1 and samples nothing.

layout(set = 1, binding = 0) uniform texture2D u_texture;
layout(set = 1, binding = 1) uniform sampler u_sampler;

vec4 apply_texture(vec4 cf, vec2 st) {
    vec4 ct = texture(sampler2D(u_texture, u_sampler), st);
    if (pc.texture_env == 1u) {
        // GL_REPLACE
        return ct;
    }
    if (pc.texture_env == 2u) {
        // GL_DECAL
        return vec4(cf.rgb * (1.0 - ct.a) + ct.rgb * ct.a, cf.a);
    }
    // GL_MODULATE
    return cf * ct;
}
