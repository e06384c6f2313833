//! Materials: OpenGL's `glMaterial*` state, with separate front and back materials for
//! two-sided lighting (`GL_FRONT`, `GL_BACK`, `GL_FRONT_AND_BACK`).

use std::sync::Arc;

use glam::Vec3;
use serde::{Deserialize, Serialize};

use super::MetalRoughness;
use super::texture::MaterialTextures;

/// One face's material: the coefficients `K_a`, `K_d`, `K_s`, emission and the Phong exponent.
///
/// Defaults are OpenGL 2.1's: ambient 0.2, diffuse 0.8, specular 0, emission 0, shininess 0.
/// Unlike OpenGL, shininess may exceed 128 (the notes use n = 270).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Material {
    pub ambient: Vec3,
    pub diffuse: Vec3,
    pub specular: Vec3,
    pub emission: Vec3,
    pub shininess: f32,
    /// Opacity (the alpha of `GL_DIFFUSE`); carried into the output alpha, not used for blending.
    pub alpha: f32,
    /// glTF's metallic-roughness definition of this material, when it has one: the path tracer
    /// renders it (glTF's BSDF) instead of the Phong fields above, which are its local reading.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub metal_roughness: Option<MetalRoughness>,
    /// Textures and cut-out (src/scene/texture/); `None` for an untextured material, which
    /// both renderers then draw without any texture code.
    #[serde(skip)]
    pub textures: Option<Arc<MaterialTextures>>,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            ambient: Vec3::splat(0.2),
            diffuse: Vec3::splat(0.8),
            specular: Vec3::ZERO,
            emission: Vec3::ZERO,
            shininess: 0.0,
            alpha: 1.0,
            metal_roughness: None,
            textures: None,
        }
    }
}

impl Material {
    pub fn has_specular(&self) -> bool {
        self.specular != Vec3::ZERO
    }

    pub fn has_emission(&self) -> bool {
        self.emission != Vec3::ZERO
    }

    /// `1 / max(K_d + K_s)` over the channels when that sum exceeds 1 (the material reflects
    /// more than it receives), else `None`. The path tracer scales both coefficients by it to
    /// conserve energy; the local model, as OpenGL, does not.
    pub fn energy_scale(&self) -> Option<f32> {
        let total = (self.diffuse.max(Vec3::ZERO) + self.specular.max(Vec3::ZERO)).max_element();
        (total > 1.0).then(|| 1.0 / total)
    }
}

/// The materials of both faces of a surface. With two-sided lighting off, only `front` is used
/// (on both faces, as OpenGL does).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct FacedMaterial {
    pub front: Material,
    pub back: Material,
}

impl FacedMaterial {
    /// The same material on both faces (`GL_FRONT_AND_BACK`).
    pub fn both(m: Material) -> Self {
        Self {
            front: m.clone(),
            back: m,
        }
    }
}
