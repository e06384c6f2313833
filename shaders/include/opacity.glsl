// The opacity texture of set 2 (a sampled image and its sampler, with the texture's own filters
// and wraps): its red channel multiplies the fragment's alpha after the texture environment,
// before the alpha test, as the path tracer's cut-out does (src/trace/cutout.rs). Only variants
// with OPACITY include this; other objects bind no set 2 and sample nothing.

layout(set = 2, binding = 0) uniform texture2D u_opacity;
layout(set = 2, binding = 1) uniform sampler u_opacity_sampler;

float opacity(vec2 st) {
    return texture(sampler2D(u_opacity, u_opacity_sampler), st).r;
}
