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
//! definition is read as glTF's BSDF instead ([`super::bsdf_gltf`]).

use std::f32::consts::{FRAC_1_PI, PI};

use glam::Vec3;

use super::bsdf_gltf::GltfBsdf;
use crate::scene::{Material, SpecularModel};

/// An orthonormal basis around `n` (Duff et al. 2017, "Building an Orthonormal Basis, Revisited").
pub fn basis(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        Vec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}

/// A direction around `axis` at polar cosine `cos_t` and azimuth `2π·u`.
fn around(axis: Vec3, cos_t: f32, u: f32) -> Vec3 {
    let (t, b) = basis(axis);
    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    let phi = 2.0 * PI * u;
    (t * phi.cos() + b * phi.sin()) * sin_t + axis * cos_t
}

/// Cosine-weighted direction in the hemisphere of `n` (Malley's method on a concentric disk).
pub fn cosine_hemisphere(n: Vec3, u: [f32; 2]) -> Vec3 {
    let a = 2.0 * u[0] - 1.0;
    let b = 2.0 * u[1] - 1.0;
    // Shirley–Chiu's concentric map. Its angle is `π/4·t` with |t| ≤ 1, or `π/2` minus that,
    // so a sine and cosine on [−π/4, π/4] suffice.
    let (x, y) = if a == 0.0 && b == 0.0 {
        (0.0, 0.0)
    } else if a.abs() > b.abs() {
        let (s, c) = sin_cos_quarter(PI / 4.0 * (b / a));
        (a * c, a * s)
    } else {
        let (s, c) = sin_cos_quarter(PI / 4.0 * (a / b));
        (b * s, b * c)
    };
    let z = (1.0 - x * x - y * y).max(0.0).sqrt();
    let (t, bt) = basis(n);
    // Unit length to a few ulps already (an orthonormal frame, x² + y² + z² = 1): no
    // normalisation, whose square root and division cost more than the rest of the map.
    t * x + bt * y + n * z
}

/// `(sin θ, cos θ)` for |θ| ≤ π/4 from their Taylor series to θ⁹ and θ¹⁰, whose remainders
/// there (below 2·10⁻⁹ and 10⁻¹⁰) are under half an ulp of `f32`: as accurate as `sin_cos`,
/// several times cheaper.
#[inline]
fn sin_cos_quarter(t: f32) -> (f32, f32) {
    let t2 = t * t;
    let horner = |c: &[f32]| {
        c.iter()
            .rev()
            .skip(1)
            .fold(c[c.len() - 1], |acc, &k| k + t2 * acc)
    };
    (t * horner(&SIN_TAYLOR), horner(&COS_TAYLOR))
}

/// Taylor coefficients of `sin θ / θ` and `cos θ` in powers of `θ²`, lowest first, as constants
/// to multiply by (`t2 / 362_880.0` would be a division). The lanes' cosine sample
/// ([`super::lanes`]) evaluates the same polynomials in the same order.
pub(super) const SIN_TAYLOR: [f32; 5] =
    [1.0, -1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0, 1.0 / 362_880.0];
pub(super) const COS_TAYLOR: [f32; 6] = [
    1.0,
    -0.5,
    1.0 / 24.0,
    -1.0 / 720.0,
    1.0 / 40_320.0,
    -1.0 / 3_628_800.0,
];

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

/// A sampled direction with the pdf of the whole mixture.
#[derive(Debug, Clone, Copy)]
pub struct BsdfSample {
    pub wi: Vec3,
    pub pdf: f32,
    /// `f·cos θ / pdf`, the factor the sample puts on a path's throughput.
    pub weight: Vec3,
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
    fn quarter_sin_cos_matches_f64_to_an_ulp() {
        for i in -1000..=1000 {
            let t = i as f32 / 1000.0 * PI / 4.0;
            let (s, c) = sin_cos_quarter(t);
            let (s64, c64) = (t as f64).sin_cos();
            assert!(
                (s as f64 - s64).abs() <= 1.2e-7 * s64.abs().max(1e-3),
                "sin {t}: {s} vs {s64}"
            );
            assert!((c as f64 - c64).abs() <= 1.2e-7, "cos {t}: {c} vs {c64}");
        }
    }

    #[test]
    fn cosine_samples_are_unit_length_and_above_the_normal() {
        let r = |k: u32| super::super::sampler::hash(k) as f32 / u32::MAX as f32;
        let mut worst = 0.0f64;
        for i in 0..20_000u32 {
            let n = Vec3::new(r(i * 5) - 0.5, r(i * 5 + 1) - 0.5, r(i * 5 + 2) - 0.5);
            let n = if i % 7 == 0 {
                Vec3::NEG_Z
            } else {
                n.normalize()
            };
            let w = cosine_hemisphere(n, [r(i * 5 + 3), r(i * 5 + 4)]);
            let len = (w.x as f64).hypot(w.y as f64).hypot(w.z as f64);
            worst = worst.max((len - 1.0).abs());
            assert!(w.dot(n) >= 0.0, "{n} {w}");
        }
        assert!(worst < 1e-6, "length off by {worst}");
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
}
