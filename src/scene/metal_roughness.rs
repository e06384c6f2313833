//! glTF 2.0's metallic-roughness material, kept beside its Phong mapping: one definition, two
//! readings. The local model (and OpenGL) renders the Phong fields of [`Material`]; the path
//! tracer renders glTF's own BSDF (`trace::bsdf_gltf`) from the [`MetalRoughness`] a material
//! carries. docs/gltf-mapping.md lists both readings.

use glam::Vec3;
use serde::{Deserialize, Serialize};

use super::Material;

/// Dielectric reflectance at normal incidence: glTF's metallic-roughness model uses F0 = 0.04
/// (an index of refraction of 1.5).
pub const DIELECTRIC_F0: f32 = 0.04;

/// Smallest GGX α the Phong mapping uses: α = 0.01 gives shininess 2/α² − 2 = 19998 instead of
/// ∞ at roughness 0.
pub const MIN_ALPHA: f32 = 0.01;

/// `pbrMetallicRoughness`'s constant factors. All three lie in [0, 1] (checked by
/// `scene::validate`); glTF's `α = roughness²`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetalRoughness {
    pub base_color: Vec3,
    pub metallic: f32,
    pub roughness: f32,
}

impl MetalRoughness {
    /// Reflectance at normal incidence, `mix(0.04, base, metallic)`.
    pub fn f0(&self) -> Vec3 {
        Vec3::splat(DIELECTRIC_F0).lerp(self.base_color, self.metallic)
    }

    /// Checks the ranges glTF allows: every value finite and in [0, 1]. The error names the
    /// offending key (`base_color`, `metallic`, `roughness`) and says why.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        let c = self.base_color;
        if !(c.is_finite() && c.min_element() >= 0.0 && c.max_element() <= 1.0) {
            return Err((
                "base_color",
                format!("{c} must lie in [0, 1] in every channel"),
            ));
        }
        for (key, x) in [("metallic", self.metallic), ("roughness", self.roughness)] {
            if !(0.0..=1.0).contains(&x) {
                return Err((key, format!("{x} must lie in [0, 1]")));
            }
        }
        Ok(())
    }

    /// The Phong reading, energy-conserving (`K_d + K_s ≤ 1` wherever `base ≤ 1`):
    /// specular = F0 = mix(0.04, base, metallic); diffuse = base·(1 − metallic)·(1 − 0.04), the
    /// part glTF's `fresnel_mix` leaves to the diffuse layer at normal incidence, so that at
    /// normal incidence the two lobes reflect what glTF's BSDF does there (a white dielectric:
    /// 0.96 + 0.04 = 1); shininess n = 2/α² − 2 with α = roughness² (clamped to
    /// [`MIN_ALPHA`]); ambient = diffuse (`glColorMaterial(GL_AMBIENT_AND_DIFFUSE)`).
    pub fn phong(&self, emission: Vec3, alpha: f32) -> Material {
        let metallic = self.metallic.clamp(0.0, 1.0);
        let diffuse = self.base_color * ((1.0 - metallic) * (1.0 - DIELECTRIC_F0));
        Material {
            ambient: diffuse,
            diffuse,
            specular: Vec3::splat(DIELECTRIC_F0).lerp(self.base_color, metallic),
            emission,
            shininess: shininess_from_roughness(self.roughness),
            alpha,
            metal_roughness: Some(*self),
        }
    }
}

/// The Blinn-Phong exponent whose lobe matches a Beckmann/GGX lobe of width α = roughness²
/// (Walter et al. 2007): n = 2/α² − 2; roughness 1 gives 0.
pub fn shininess_from_roughness(roughness: f32) -> f32 {
    let alpha = (roughness.clamp(0.0, 1.0) * roughness.clamp(0.0, 1.0)).max(MIN_ALPHA);
    (2.0 / (alpha * alpha) - 2.0).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_phong_reading_conserves_energy_and_keeps_the_definition() {
        for base in [0.0, 0.3, 0.6, 1.0] {
            for metallic in [0.0, 0.25, 0.9, 1.0] {
                let mr = MetalRoughness {
                    base_color: Vec3::splat(base),
                    metallic,
                    roughness: 0.5,
                };
                let m = mr.phong(Vec3::ZERO, 1.0);
                let sum = (m.diffuse + m.specular).max_element();
                assert!(sum <= 1.0 + 1e-6, "base {base} metallic {metallic}: {sum}");
                assert_eq!(m.metal_roughness, Some(mr));
                assert_eq!(m.energy_scale(), None);
            }
        }
        // A white dielectric reflects exactly 1 at normal incidence: 0.96 diffuse + 0.04.
        let white = MetalRoughness {
            base_color: Vec3::ONE,
            metallic: 0.0,
            roughness: 1.0,
        }
        .phong(Vec3::ZERO, 1.0);
        assert_eq!(white.diffuse, Vec3::splat(0.96));
        assert_eq!(white.diffuse + white.specular, Vec3::ONE);
    }
}
