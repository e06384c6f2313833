//! Shader variants: which compiled SPIR-V pair an object is drawn with, chosen from
//! [`SceneFeatures`] so that code a scene does not need (spots, attenuation, specular,
//! two-sided lighting, ...) is not even in the shader.

use crate::scene::{FlatSource, SceneFeatures, Shading};

include!("variant_flags.rs");

mod table {
    include!(concat!(env!("OUT_DIR"), "/shader_table.rs"));
}

/// One shader variant: a mode (index into [`MODES`]) and feature flags (bits of [`FLAGS`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Variant {
    pub mode: usize,
    pub flags: u32,
}

fn mode_index(name: &str) -> usize {
    MODES
        .iter()
        .position(|m| *m == name)
        .expect("mode names are constants of variant_flags.rs")
}

impl Variant {
    /// The variant for an object drawn with `shading` in a scene with `features`. With
    /// `all_features`, spot, attenuation and specular code are included whether or not the
    /// scene needs them (they compute the same colour there: a factor of 1, or `+0`), which is
    /// what the benchmark compares against.
    pub fn select(
        features: &SceneFeatures,
        shading: Shading,
        flat_source: FlatSource,
        aov: bool,
        all_features: bool,
    ) -> Self {
        let aov_flag = if aov { FLAG_AOV } else { 0 };
        let color_flag = if features.vertex_colors {
            FLAG_VERTEX_COLOR
        } else {
            0
        };
        if !features.lighting {
            let texture_flag = if features.textures { FLAG_TEXTURE } else { 0 };
            // With lighting off, flat shading still shows one colour per triangle: the
            // provoking vertex's (GL 2.1 §2.14.7), which UNLIT_FLAT passes unchanged.
            return Self {
                mode: mode_index(if shading == Shading::Flat {
                    "UNLIT_FLAT"
                } else {
                    "UNLIT"
                }),
                flags: aov_flag | texture_flag | color_flag,
            };
        }
        let mode = mode_index(match (shading, flat_source) {
            (Shading::Flat, FlatSource::FaceNormal) => "FLAT_FACE",
            (Shading::Flat, _) => "FLAT",
            (Shading::Gouraud, _) => "GOURAUD",
            (Shading::Phong, _) => "PHONG_SHADING",
        });
        let mut flags = aov_flag | color_flag;
        let set = |flags: &mut u32, on: bool, flag: u32| {
            if on {
                *flags |= flag;
            }
        };
        set(
            &mut flags,
            features.spot_lights > 0 || all_features,
            FLAG_SPOT,
        );
        set(
            &mut flags,
            features.attenuation || all_features,
            FLAG_ATTENUATION,
        );
        let specular = features.specular || all_features;
        set(&mut flags, specular, FLAG_SPECULAR);
        set(
            &mut flags,
            specular && features.local_viewer,
            FLAG_LOCAL_VIEWER,
        );
        set(
            &mut flags,
            specular && features.phong_specular,
            FLAG_PHONG_SPECULAR,
        );
        set(&mut flags, features.two_sided, FLAG_TWO_SIDED);
        // Only texturing and Gouraud interpolation tell the two colour controls apart.
        let separable = features.textures || shading == Shading::Gouraud;
        set(
            &mut flags,
            separable && specular && features.separate_specular,
            FLAG_SEPARATE_SPECULAR,
        );
        set(&mut flags, features.textures, FLAG_TEXTURE);
        Self { mode, flags }
    }

    /// This variant with the opacity texture's code (`FLAG_OPACITY`) when `on`: what the
    /// object's front material decides, whatever the scene's other features.
    pub fn with_opacity(self, on: bool) -> Self {
        Self {
            flags: if on {
                self.flags | FLAG_OPACITY
            } else {
                self.flags
            },
            ..self
        }
    }

    /// This variant lit by the compute pass (`FLAG_PRELIT`) when `on` and it can be: a
    /// Gouraud variant with the plain vertex layout (see [`PRELIT_EXCLUDED_FLAGS`]).
    pub fn with_prelit(self, on: bool) -> Self {
        self.with_flag_if_valid(FLAG_PRELIT, on)
    }

    /// With `on`, this variant plus `flag` where that combination is compiled; else `self`.
    fn with_flag_if_valid(self, flag: u32, on: bool) -> Self {
        let with = Self {
            flags: self.flags | flag,
            ..self
        };
        if on && variant_is_valid(with.mode, with.flags) {
            with
        } else {
            self
        }
    }

    /// Lit by the compute pass before the draw.
    pub fn prelit(&self) -> bool {
        self.has(FLAG_PRELIT)
    }

    /// With `on` (the object's lights fit the uniform block), the variant that reads its
    /// lights from it, where there is one (Phong); otherwise `self`.
    pub fn with_uniform_lights(self, on: bool) -> Self {
        self.with_flag_if_valid(FLAG_UNIFORM_LIGHTS, on)
    }

    /// Reads the draw's lights from the uniform block at its run (a dynamic offset).
    pub fn uniform_lights(&self) -> bool {
        self.has(FLAG_UNIFORM_LIGHTS)
    }

    pub fn name(&self) -> String {
        variant_name(self.mode, self.flags)
    }

    pub fn has(&self, flag: u32) -> bool {
        self.flags & flag != 0
    }

    pub fn mode_name(&self) -> &'static str {
        MODES[self.mode]
    }

    /// The vertices carry a colour (a vec4 after the other attributes).
    pub fn vertex_color(&self) -> bool {
        self.has(FLAG_VERTEX_COLOR)
    }

    /// Flat face-normal shading draws de-indexed corners with a third attribute (the centroid).
    pub fn face_normal(&self) -> bool {
        self.mode_name() == "FLAT_FACE"
    }

    /// The compiled (vertex, fragment) SPIR-V, as bytes.
    pub fn spirv(&self) -> Option<(&'static [u8], &'static [u8])> {
        let name = self.name();
        table::SHADERS
            .iter()
            .find(|(n, _, _)| *n == name)
            .map(|(_, v, f)| (*v, *f))
    }

    /// The compiled compute pass of a PRELIT variant, as bytes.
    pub fn compute_spirv(&self) -> Option<&'static [u8]> {
        let name = self.name();
        table::COMPUTE_SHADERS
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, c)| *c)
    }
}

/// Number of compiled variants (each a vertex and a fragment stage).
pub fn compiled_variant_count() -> usize {
    table::SHADERS.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_valid_variant_is_compiled() {
        let mut n = 0;
        for mode in 0..MODES.len() {
            for flags in 0..(1u32 << FLAGS.len()) {
                if variant_is_valid(mode, flags) {
                    n += 1;
                    let v = Variant { mode, flags };
                    let (vert, frag) = v.spirv().expect("compiled");
                    // SPIR-V magic number, little-endian.
                    assert_eq!(&vert[..4], &[0x03, 0x02, 0x23, 0x07], "{}", v.name());
                    assert_eq!(&frag[..4], &[0x03, 0x02, 0x23, 0x07], "{}", v.name());
                }
            }
        }
        assert_eq!(n, compiled_variant_count());
    }

    /// Every PRELIT variant has its compute pass; the plain Gouraud variants become PRELIT,
    /// textured ones and other modes stay as they are.
    #[test]
    fn prelit_variants_have_a_compute_pass() {
        let mut prelit = 0;
        for mode in 0..MODES.len() {
            for flags in 0..(1u32 << FLAGS.len()) {
                let v = Variant { mode, flags };
                if variant_is_valid(mode, flags) && v.prelit() {
                    prelit += 1;
                    let comp = v.compute_spirv().expect("compiled");
                    assert_eq!(&comp[..4], &[0x03, 0x02, 0x23, 0x07], "{}", v.name());
                }
            }
        }
        assert_eq!(prelit, table::COMPUTE_SHADERS.len());
        let lit = SceneFeatures {
            lighting: true,
            specular: true,
            two_sided: true,
            ..SceneFeatures::default()
        };
        let pick = |features: &SceneFeatures, shading| {
            Variant::select(features, shading, FlatSource::LastVertex, false, false)
                .with_prelit(true)
                .prelit()
        };
        assert!(pick(&lit, Shading::Gouraud));
        assert!(!pick(&lit, Shading::Phong));
        assert!(!pick(&lit, Shading::Flat));
        let textured = SceneFeatures {
            textures: true,
            ..lit.clone()
        };
        assert!(!pick(&textured, Shading::Gouraud));
    }

    /// GL_SEPARATE_SPECULAR_COLOR changes an untextured object's colour only where colours are
    /// interpolated: its variant goes to Gouraud shading alone (and to textured objects).
    #[test]
    fn separate_specular_goes_where_it_changes_the_colour() {
        let features = SceneFeatures {
            lighting: true,
            specular: true,
            separate_specular: true,
            ..SceneFeatures::default()
        };
        let pick = |shading, textures| {
            let f = SceneFeatures {
                textures,
                ..features.clone()
            };
            Variant::select(&f, shading, FlatSource::LastVertex, false, false)
                .has(FLAG_SEPARATE_SPECULAR)
        };
        assert!(pick(Shading::Gouraud, false));
        assert!(!pick(Shading::Phong, false));
        assert!(!pick(Shading::Flat, false));
        assert!(pick(Shading::Phong, true));
        assert!(pick(Shading::Flat, true));
    }
}
