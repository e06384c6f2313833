#version 450
// Fragment stage of the local model (see local.vert for the modes). PHONG_SHADING lights each
// pixel with the interpolated normal; the other modes show the interpolated (or flat) colour,
// front or back by gl_FrontFacing. AOV adds the eye-space position and the normal each pixel
// saw, so a test can evaluate the f64 equation at exactly those inputs. OPACITY multiplies the
// alpha by the opacity texture's red channel before the alpha test (see opacity.glsl), which
// runs where the alpha can vary over a face: TEXTURE, OPACITY and VERTEX_COLOR. Gouraud's
// SEPARATE_SPECULAR adds the interpolated secondary colour after texturing, or after nothing.

#include "lighting.glsl"
#ifdef TEXTURE
#include "texture.glsl"
layout(location = 4) in vec2 v_uv;
#endif
#ifdef OPACITY
#include "opacity.glsl"
layout(location = 8) in vec2 v_opacity_uv;
#endif

#ifdef PHONG_SHADING
layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
#ifdef VERTEX_COLOR
layout(location = 7) in vec4 v_color;
#endif
#else
#if defined(FLAT) || defined(FLAT_FACE) || defined(UNLIT_FLAT)
layout(location = 0) flat in vec4 v_front;
#ifdef TWO_SIDED
layout(location = 1) flat in vec4 v_back;
#endif
#else
layout(location = 0) in vec4 v_front;
#ifdef TWO_SIDED
layout(location = 1) in vec4 v_back;
#endif
#endif
#ifdef AOV
layout(location = 2) in vec3 v_position;
layout(location = 3) in vec3 v_normal;
#endif
#ifdef SEPARATE_SPECULAR
#if defined(FLAT) || defined(FLAT_FACE)
layout(location = 5) flat in vec3 v_front_secondary;
#ifdef TWO_SIDED
layout(location = 6) flat in vec3 v_back_secondary;
#endif
#else
layout(location = 5) in vec3 v_front_secondary;
#ifdef TWO_SIDED
layout(location = 6) in vec3 v_back_secondary;
#endif
#endif
#endif
#endif

layout(location = 0) out vec4 o_color;
#ifdef AOV
// xyz: eye-space position; w: 1 for a front face, 0 for a back face.
layout(location = 1) out vec4 o_position;
// xyz: eye-space normal as interpolated (before normalisation); w: object index.
layout(location = 2) out vec4 o_normal;
#endif

void main() {
#ifdef PHONG_SHADING
#ifdef VERTEX_COLOR
    vertex_color = v_color;
#endif
    o_color = finish(shade(v_position, v_normal, gl_FrontFacing));
#ifdef SEPARATE_SPECULAR
    vec3 secondary = finish(vec4(secondary_color, 0.0)).rgb;
#endif
#else
    // Clamped vertex colours interpolate into [0, 1] only up to rounding, which a float target
    // would keep (lavapipe overshoots by 1e-3 at tiny scene scales): clamp again, as writing to
    // OpenGL's fixed-point framebuffer does.
#ifdef TWO_SIDED
    o_color = finish(gl_FrontFacing ? v_front : v_back);
#ifdef SEPARATE_SPECULAR
    vec3 secondary = gl_FrontFacing ? v_front_secondary : v_back_secondary;
#endif
#else
    o_color = finish(v_front);
#ifdef SEPARATE_SPECULAR
    vec3 secondary = v_front_secondary;
#endif
#endif
#endif
#ifdef TEXTURE
    o_color = apply_texture(o_color, v_uv);
#endif
#ifdef OPACITY
    o_color.a *= opacity(v_opacity_uv);
#endif
#ifdef SEPARATE_SPECULAR
    // OpenGL's colour sum (§3.9): the secondary colour after texturing.
    o_color = finish(vec4(o_color.rgb + secondary, o_color.a));
#endif
#if defined(TEXTURE) || defined(OPACITY) || defined(VERTEX_COLOR)
    // The alpha test (§4.1.4) as glAlphaFunc(GL_GEQUAL, cutoff): glTF's MASK, in the variants
    // whose alpha varies over a face (a vertex colour's alpha, as glTF's COLOR_0 multiplies
    // the base alpha); pc.alpha_cutoff is -1 without a cut-out. A constant alpha below the
    // cutoff culls the side instead (src/raster/cutout.rs).
    if (o_color.a < pc.alpha_cutoff) {
        discard;
    }
#endif
#ifdef AOV
    o_position = vec4(v_position, gl_FrontFacing ? 1.0 : 0.0);
    o_normal = vec4(v_normal, float(pc.object_index));
#endif
}
