//! The physical reading of an OpenGL material: a Lambertian lobe `K_d/π` plus the
//! energy-normalised specular lobe of the scene's specular model, importance-sampled.
//!
//! - Phong: `K_s (n+2)/(2π) cosⁿα`, `α` between `wi` and the mirror direction of `wo`
//!   (Lafortune & Willems 1994, "Using the modified Phong reflectance model for physically based
//!   rendering"); sampled with pdf `(n+1)/(2π) cosⁿα`.
//! - Blinn-Phong: `K_s (n+2)(n+4) / (8π (2^(−n/2) + n)) cosⁿθ_h`, the factor that makes the
//!   albedo exactly `K_s` at normal incidence (F. Giesen, "Derivation of Phong and Blinn-Phong
//!   BRDF normalization factors", 2009; ≈ the popular `(n+8)/(8π)`, which overshoots for small
//!   `n`); half vectors sampled with pdf `(n+1)/(2π) cosⁿθ_h`.
//!
//! Materials whose `K_d + K_s` exceeds 1 in a channel are scaled down to conserve energy; a
//! material without `K_s` has no specular lobe at all. A material with a glTF metal/roughness
//! definition is read as glTF's BSDF instead ([`gltf`]).

use std::f32::consts::{FRAC_1_PI, PI};

use glam::Vec3;

mod gltf;
mod sampling;

use crate::scene::{Material, SpecularModel};
use gltf::GltfBsdf;
pub use sampling::BsdfSample;
pub(super) use sampling::{COS_TAYLOR, SIN_TAYLOR};
use sampling::{around, cosine_hemisphere};

fn reflect(w: Vec3, n: Vec3) -> Vec3 {
    2.0 * n.dot(w) * n - w
}

/// Reflectance of one face.
#[derive(Debug, Clone, PartialEq)]
pub struct Bsdf {
    pub kd: Vec3,
    pub ks: Vec3,
    pub exponent: f32,
    pub model: SpecularModel,
    /// Probability of sampling the specular lobe.
    p_spec: f32,
    /// glTF's BSDF, which replaces the Phong lobes above where the material has one (`kd`
    /// then only gives the colour shown with lighting off).
    gltf: Option<GltfBsdf>,
}

impl Bsdf {
    /// The physical reading of `m`; also returns the factor applied to conserve energy when
    /// `K_d + K_s > 1` in some channel.
    pub fn from_material(m: &Material, model: SpecularModel) -> (Self, Option<f32>) {
        if let Some(mr) = &m.metal_roughness {
            let bsdf = Self {
                kd: m.diffuse.max(Vec3::ZERO),
                ks: m.specular.max(Vec3::ZERO),
                exponent: m.shininess.max(0.0),
                model,
                p_spec: 1.0,
                gltf: Some(GltfBsdf::new(mr)),
            };
            return (bsdf, None);
        }
        let kd = m.diffuse.max(Vec3::ZERO);
        let ks = m.specular.max(Vec3::ZERO);
        let scale = m.energy_scale();
        let s = scale.unwrap_or(1.0);
        let (kd, ks) = (kd * s, ks * s);
        let wd = kd.element_sum();
        let ws = ks.element_sum();
        let p_spec = if ws > 0.0 { ws / (wd + ws) } else { 0.0 };
        (
            Self {
                kd,
                ks,
                exponent: m.shininess.max(0.0),
                model,
                p_spec,
                gltf: None,
            },
            scale,
        )
    }

    pub fn is_black(&self) -> bool {
        self.gltf.is_none() && self.kd == Vec3::ZERO && self.ks == Vec3::ZERO
    }

    pub fn has_specular(&self) -> bool {
        self.p_spec > 0.0
    }

    /// The albedo shown in the `albedo` AOV.
    pub fn albedo(&self) -> Vec3 {
        match &self.gltf {
            Some(g) => g.albedo(),
            None => self.kd + self.ks,
        }
    }

    /// The specular lobe's cosine and normalisation for `wo`, `wi` around `n`.
    fn specular(&self, n: Vec3, wo: Vec3, wi: Vec3) -> (f32, f32) {
        let e = self.exponent;
        match self.model {
            SpecularModel::Phong => {
                let c = reflect(wo, n).dot(wi).max(0.0);
                (c, (e + 2.0) / (2.0 * PI))
            }
            SpecularModel::Blinn => {
                let h = (wo + wi).normalize_or_zero();
                let norm = (e + 2.0) * (e + 4.0) / (8.0 * PI * ((-e / 2.0).exp2() + e));
                (n.dot(h).max(0.0), norm)
            }
        }
    }

    /// The diffuse and specular parts of `f(wo, wi)`; zero unless both lie above `n`.
    pub fn eval(&self, n: Vec3, wo: Vec3, wi: Vec3) -> (Vec3, Vec3) {
        if let Some(g) = &self.gltf {
            return g.eval(n, wo, wi);
        }
        if n.dot(wi) <= 0.0 || n.dot(wo) <= 0.0 {
            return (Vec3::ZERO, Vec3::ZERO);
        }
        let fd = self.kd * FRAC_1_PI;
        if !self.has_specular() {
            return (fd, Vec3::ZERO);
        }
        let (c, norm) = self.specular(n, wo, wi);
        let lobe = if c > 0.0 {
            norm * c.powf(self.exponent)
        } else {
            0.0
        };
        (fd, self.ks * lobe)
    }

    /// Solid-angle pdf of [`Bsdf::sample`] returning `wi`.
    pub fn pdf(&self, n: Vec3, wo: Vec3, wi: Vec3) -> f32 {
        if let Some(g) = &self.gltf {
            return g.pdf(n, wo, wi);
        }
        let cos_i = n.dot(wi);
        if cos_i <= 0.0 || n.dot(wo) <= 0.0 {
            return 0.0;
        }
        let pd = cos_i * FRAC_1_PI;
        if !self.has_specular() {
            return pd;
        }
        let e = self.exponent;
        let ps = match self.model {
            SpecularModel::Phong => {
                let c = reflect(wo, n).dot(wi).max(0.0);
                (e + 1.0) / (2.0 * PI) * c.powf(e)
            }
            SpecularModel::Blinn => {
                let h = (wo + wi).normalize_or_zero();
                let c = n.dot(h).max(0.0);
                let wo_h = wo.dot(h);
                if wo_h <= 0.0 {
                    0.0
                } else {
                    (e + 1.0) / (2.0 * PI) * c.powf(e) / (4.0 * wo_h)
                }
            }
        };
        (1.0 - self.p_spec) * pd + self.p_spec * ps
    }

    /// Samples `wi` from the lobe mixture; `u_lobe` picks the lobe, `u` the direction.
    pub fn sample(&self, n: Vec3, wo: Vec3, u_lobe: f32, u: [f32; 2]) -> Option<BsdfSample> {
        if let Some(g) = &self.gltf {
            return g.sample(n, wo, u_lobe, u);
        }
        if n.dot(wo) <= 0.0 || self.is_black() {
            return None;
        }
        if !self.has_specular() {
            // Lambertian only: f = K_d/π, pdf = cos θ/π, no need to evaluate the mixture.
            let wi = cosine_hemisphere(n, u);
            let pdf = n.dot(wi) * FRAC_1_PI;
            // f·cos θ / pdf = K_d exactly, with no division.
            return (pdf > 0.0).then_some(BsdfSample {
                wi,
                pdf,
                weight: self.kd,
            });
        }
        let wi = if u_lobe >= self.p_spec {
            cosine_hemisphere(n, u)
        } else {
            let cos_t = u[0].powf(1.0 / (self.exponent + 1.0));
            match self.model {
                SpecularModel::Phong => around(reflect(wo, n), cos_t, u[1]),
                SpecularModel::Blinn => reflect(wo, around(n, cos_t, u[1])),
            }
        };
        let pdf = self.pdf(n, wo, wi);
        if pdf.is_nan() || pdf <= 0.0 || !pdf.is_finite() {
            return None;
        }
        let (fd, fs) = self.eval(n, wo, wi);
        Some(BsdfSample {
            wi,
            pdf,
            weight: (fd + fs) * (n.dot(wi) / pdf),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trace::sampler::Sampler;

    fn material(kd: f32, ks: f32, n: f32) -> Material {
        Material {
            diffuse: Vec3::splat(kd),
            specular: Vec3::splat(ks),
            shininess: n,
            ..Material::default()
        }
    }

    /// Directional albedo `∫ f cos dωi` by importance sampling, and by uniform sampling.
    fn albedo(b: &Bsdf, wo: Vec3) -> (f32, f32) {
        let n = Vec3::Z;
        let count = 1 << 16;
        let (mut is, mut uni) = (0.0f64, 0.0f64);
        for i in 0..count {
            let mut s = Sampler::new(1, i, 7);
            let (ul, u) = (s.next_1d(), s.next_2d());
            if let Some(x) = b.sample(n, wo, ul, u) {
                is += x.weight.x as f64;
            }
            let z = u[0];
            let r = (1.0 - z * z).sqrt();
            let phi = 2.0 * PI * u[1];
            let wi = Vec3::new(r * phi.cos(), r * phi.sin(), z);
            let (fd, fs) = b.eval(n, wo, wi);
            uni += ((fd + fs).x * z * 2.0 * PI) as f64;
        }
        ((is / count as f64) as f32, (uni / count as f64) as f32)
    }

    #[test]
    fn lambertian_albedo_is_kd() {
        let (b, _) = Bsdf::from_material(&material(0.6, 0.0, 0.0), SpecularModel::Phong);
        assert!(!b.has_specular());
        let (is, uni) = albedo(&b, Vec3::new(0.3, 0.0, 0.9).normalize());
        assert!((is - 0.6).abs() < 1e-3, "{is}");
        assert!((uni - 0.6).abs() < 1e-2, "{uni}");
    }

    #[test]
    fn sampling_matches_evaluation_and_conserves_energy() {
        for model in [SpecularModel::Phong, SpecularModel::Blinn] {
            for n in [0.0, 1.0, 10.0, 50.0] {
                let (b, _) = Bsdf::from_material(&material(0.0, 1.0, n), model);
                for wo in [
                    Vec3::Z,
                    Vec3::new(0.6, 0.0, 0.8),
                    Vec3::new(0.0, 0.95, 0.3122),
                ] {
                    let (is, uni) = albedo(&b, wo.normalize());
                    let tol = 0.03 * uni.max(0.1);
                    assert!(
                        (is - uni).abs() < tol,
                        "{model:?} n={n} {wo}: {is} vs {uni}"
                    );
                    assert!(is <= 1.005, "{model:?} n={n} {wo}: albedo {is}");
                }
            }
        }
    }

    #[test]
    fn brass_like_materials_are_scaled_to_conserve_energy() {
        let (b, scale) = Bsdf::from_material(&material(0.8, 0.9, 27.9), SpecularModel::Blinn);
        let s = scale.expect("scaled");
        assert!((s - 1.0 / 1.7).abs() < 1e-6);
        assert!((b.kd + b.ks).max_element() <= 1.0 + 1e-6);
        assert!(
            Bsdf::from_material(&material(0.5, 0.5, 1.0), SpecularModel::Blinn)
                .1
                .is_none()
        );
    }

    #[test]
    fn the_phong_bsdf_reads_a_metal_roughness_material_as_gltf() {
        use crate::scene::MetalRoughness;
        let mr = MetalRoughness {
            base_color: Vec3::new(1.0, 0.766, 0.336),
            metallic: 0.9,
            roughness: 0.3,
            specular: 1.0,
        };
        let (b, scale) = Bsdf::from_material(&mr.phong(Vec3::ZERO, 1.0), SpecularModel::Blinn);
        assert_eq!(scale, None);
        let g = GltfBsdf::new(&mr);
        let n = Vec3::new(0.0, 0.6, 0.8);
        let (o, i) = (
            Vec3::new(0.3, 0.5, 0.81).normalize(),
            Vec3::new(-0.2, 0.7, 0.68).normalize(),
        );
        assert_eq!(b.eval(n, o, i), g.eval(n, o, i));
        assert_eq!(b.pdf(n, o, i), g.pdf(n, o, i));
        assert_eq!(b.albedo(), g.albedo());
        assert!(b.has_specular() && !b.is_black());
        let plain = Material::default();
        let (p, _) = Bsdf::from_material(&plain, SpecularModel::Blinn);
        assert_ne!(p.eval(n, o, i), g.eval(n, o, i));
    }
}
