//! glTF 2.0's metallic-roughness material, kept beside its Phong mapping: one definition, two
//! readings. The local model (and OpenGL) renders the Phong fields of [`Material`]; the path
//! tracer renders glTF's own BSDF (`trace::bsdf::gltf`) from the [`MetalRoughness`] a material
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

/// `pbrMetallicRoughness`'s constant factors and KHR_materials_specular's `specularFactor`.
/// All lie in [0, 1] (checked by `scene::validate`); glTF's `α = roughness²`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetalRoughness {
    pub base_color: Vec3,
    pub metallic: f32,
    pub roughness: f32,
    /// The dielectric layer's strength (KHR_materials_specular): it scales the layer's F0
    /// (0.04) and F90 (1). 1 is glTF's core model; 0 leaves a Lambertian base with no
    /// reflection on top (what Blender exports for a Principled BSDF with specular 0).
    pub specular: f32,
}

impl MetalRoughness {
    /// The dielectric layer's reflectance at normal incidence, `0.04 · specular`.
    pub fn dielectric_f0(&self) -> f32 {
        DIELECTRIC_F0 * self.specular.clamp(0.0, 1.0)
    }

    /// Reflectance at normal incidence, `mix(0.04 · specular, base, metallic)`.
    pub fn f0(&self) -> Vec3 {
        Vec3::splat(self.dielectric_f0()).lerp(self.base_color, self.metallic)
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
        for (key, x) in [
            ("metallic", self.metallic),
            ("roughness", self.roughness),
            ("specular", self.specular),
        ] {
            if !(0.0..=1.0).contains(&x) {
                return Err((key, format!("{x} must lie in [0, 1]")));
            }
        }
        Ok(())
    }

    /// The Phong reading, energy-conserving (`K_d + K_s ≤ 1` wherever `base ≤ 1`):
    /// specular = F0 = mix(0.04·s, base, metallic); diffuse = base·(1 − metallic)·(1 − 0.04·s)
    /// (s = `specular`, 1 in glTF's core model), the
    /// part glTF's `fresnel_mix` leaves to the diffuse layer at normal incidence, so that at
    /// normal incidence the two lobes reflect what glTF's BSDF does there (a white dielectric:
    /// 0.96 + 0.04 = 1); shininess n = 2/α² − 2 with α = roughness² (clamped to
    /// [`MIN_ALPHA`]); ambient = diffuse (`glColorMaterial(GL_AMBIENT_AND_DIFFUSE)`).
    pub fn phong(&self, emission: Vec3, alpha: f32) -> Material {
        let metallic = self.metallic.clamp(0.0, 1.0);
        let f0 = self.dielectric_f0();
        let diffuse = self.base_color * ((1.0 - metallic) * (1.0 - f0));
        Material {
            ambient: diffuse,
            diffuse,
            specular: Vec3::splat(f0).lerp(self.base_color, metallic),
            emission,
            shininess: shininess_from_roughness(self.roughness),
            alpha,
            metal_roughness: Some(*self),
            textures: None,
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
                    specular: 1.0,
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
            specular: 1.0,
        }
        .phong(Vec3::ZERO, 1.0);
        assert_eq!(white.diffuse, Vec3::splat(0.96));
        assert_eq!(white.diffuse + white.specular, Vec3::ONE);
    }

    /// KHR_materials_specular's factor 0 removes the dielectric layer: all base, no specular.
    #[test]
    fn specular_zero_is_lambertian() {
        let m = MetalRoughness {
            base_color: Vec3::new(0.8, 0.5, 0.2),
            metallic: 0.0,
            roughness: 0.7,
            specular: 0.0,
        }
        .phong(Vec3::ZERO, 1.0);
        assert_eq!(m.diffuse, Vec3::new(0.8, 0.5, 0.2));
        assert_eq!(m.specular, Vec3::ZERO);
    }
}
