// The list of shader variants, shared by build.rs (which compiles each one) and by
// src/raster/variant.rs (which picks one per object): included in both with `include!`.
// A variant is a mode plus a set of feature flags, each passed to naga as a define.

/// Shading modes, one define each.
pub const MODES: [&str; 6] = [
    "UNLIT",
    "FLAT",
    "FLAT_FACE",
    "GOURAUD",
    "PHONG_SHADING",
    "UNLIT_FLAT",
];

/// Feature flags, bit `i` of a variant's flag set is `FLAGS[i]`.
pub const FLAGS: [&str; 13] = [
    "SPOT",
    "ATTENUATION",
    "SPECULAR",
    "LOCAL_VIEWER",
    "PHONG_SPECULAR",
    "TWO_SIDED",
    "AOV",
    "TEXTURE",
    "SEPARATE_SPECULAR",
    "VERTEX_COLOR",
    "OPACITY",
    "PRELIT",
    "UNIFORM_LIGHTS",
];

pub const FLAG_SPOT: u32 = 1 << 0;
pub const FLAG_ATTENUATION: u32 = 1 << 1;
pub const FLAG_SPECULAR: u32 = 1 << 2;
pub const FLAG_LOCAL_VIEWER: u32 = 1 << 3;
pub const FLAG_PHONG_SPECULAR: u32 = 1 << 4;
pub const FLAG_TWO_SIDED: u32 = 1 << 5;
pub const FLAG_AOV: u32 = 1 << 6;
/// The object's front material has a diffuse texture (descriptor set 1, texture coordinates).
pub const FLAG_TEXTURE: u32 = 1 << 7;
/// `GL_SEPARATE_SPECULAR_COLOR` on a specular object that is textured or Gouraud-shaded.
pub const FLAG_SEPARATE_SPECULAR: u32 = 1 << 8;
/// The object's mesh has vertex colours that its shading reads: through `GL_COLOR_MATERIAL`
/// when lit, as they are when unlit (a vec4 attribute at location 4).
pub const FLAG_VERTEX_COLOR: u32 = 1 << 9;
/// The object's front material has an opacity texture: its red channel multiplies the alpha
/// before the alpha test (descriptor set 2, texture coordinates of its own).
pub const FLAG_OPACITY: u32 = 1 << 10;
/// Gouraud colours lit by a compute pass before the draw (`shaders/light_vertices.comp`), for
/// big meshes: the vertex stage reads them. Only for the plain vertex layout (no texture
/// coordinates, no vertex colours) and without AOVs.
pub const FLAG_PRELIT: u32 = 1 << 11;

/// Phong shading reading the draw's lights from a uniform block (binding 3, at most
/// `MAX_UNIFORM_LIGHTS` of them, bound at the run's first row) instead of the storage buffer:
/// lavapipe loads storage-buffer data once per pixel, uniform data once per batch of them,
/// and a Phong pixel reads six vec4s a light.
pub const FLAG_UNIFORM_LIGHTS: u32 = 1 << 12;

/// Flags that change lighting; the unlit mode takes none of them.
pub const LIGHTING_FLAGS: u32 = FLAG_SPOT
    | FLAG_ATTENUATION
    | FLAG_SPECULAR
    | FLAG_LOCAL_VIEWER
    | FLAG_PHONG_SPECULAR
    | FLAG_TWO_SIDED
    | FLAG_SEPARATE_SPECULAR;

/// True for the combinations build.rs compiles: the view-vector flags need specular, the
/// separate specular colour needs specular and either a texture or Gouraud shading (GL clamps
/// the primary and secondary colours apart per vertex and interpolates them apart, so where the
/// per-vertex sum clamps, their interpolated sum differs from the interpolated clamped sum;
/// lit per pixel or flat, with no texture, both sum to the same colour), the unlit modes
/// have no lighting flags, PRELIT goes with Gouraud shading of the plain vertex layout and
/// UNIFORM_LIGHTS with Phong shading.
#[allow(dead_code)]
pub fn variant_is_valid(mode: usize, flags: u32) -> bool {
    let view_flags = FLAG_LOCAL_VIEWER | FLAG_PHONG_SPECULAR;
    mode < MODES.len()
        && flags < (1 << FLAGS.len())
        && (flags & view_flags == 0 || flags & FLAG_SPECULAR != 0)
        && (flags & FLAG_SEPARATE_SPECULAR == 0
            || (flags & FLAG_SPECULAR != 0
                && (flags & FLAG_TEXTURE != 0 || MODES[mode] == "GOURAUD")))
        && (!MODES[mode].starts_with("UNLIT") || flags & LIGHTING_FLAGS == 0)
        && (flags & FLAG_PRELIT == 0
            || (MODES[mode] == "GOURAUD" && flags & PRELIT_EXCLUDED_FLAGS == 0))
        && (flags & FLAG_UNIFORM_LIGHTS == 0 || MODES[mode] == "PHONG_SHADING")
}

/// Flags a PRELIT variant cannot have: the compute pass reads only positions and normals, and
/// its vertex stage writes no AOVs.
pub const PRELIT_EXCLUDED_FLAGS: u32 = FLAG_AOV | FLAG_TEXTURE | FLAG_VERTEX_COLOR | FLAG_OPACITY;

/// The file stem of a variant's SPIR-V, e.g. `gouraud+spot+specular`.
#[allow(dead_code)]
pub fn variant_name(mode: usize, flags: u32) -> String {
    let mut name = MODES[mode].to_lowercase();
    for (i, flag) in FLAGS.iter().enumerate() {
        if flags & (1 << i) != 0 {
            name.push('+');
            name.push_str(&flag.to_lowercase());
        }
    }
    name
}
