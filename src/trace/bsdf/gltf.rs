//! glTF 2.0's metallic-roughness BSDF (the specification's Appendix B), the path tracer's
//! reading of a material that carries a [`MetalRoughness`]:
//!
//! ```text
//! f = (1 − m)·fresnel_mix(diffuse(base), specular) + m·conductor_fresnel(base, specular)
//!   = (1 − m)·(1 − F_d(v·h))·base/π  +  F(v·h)·D(h)·V(l, v)
//! ```
//!
//! with α = roughness², the GGX distribution `D = α² / (π ((n·h)²(α² − 1) + 1)²)`, Smith's
//! height-correlated visibility `V = G₂ / (4 |n·l| |n·v|)
//! = 0.5 / (n·l √((n·v)²(1 − α²) + α²) + n·v √((n·l)²(1 − α²) + α²))`, Schlick's Fresnel
//! `F = F0 + (1 − F0)(1 − v·h)⁵` with `F0 = mix(0.04, base, m)`, and `F_d` the same with
//! F0 = 0.04 (the dielectric layer over the diffuse base).
//!
//! Sampled as a mixture: cosine-weighted directions for the diffuse part, and the GGX
//! distribution of visible normals (Heitz 2018, "Sampling the GGX Distribution of Visible
//! Normals", JCGT 7(4)) for the specular part, with pdf `G₁(v) D(h) / (4 n·v)`. `pdf` is the
//! mixture's, so the integrator's multiple importance sampling stays consistent.

use std::f32::consts::{FRAC_1_PI, PI};

use glam::Vec3;

use super::sampling::{BsdfSample, basis, cosine_hemisphere};
use crate::scene::MetalRoughness;

/// Smallest GGX α traced: roughness 0 (a perfect mirror, α = 0) is a delta lobe this
/// sampler-and-evaluate BSDF cannot hold; α = 10⁻³ is a mirror to within a thousandth of a
/// radian and keeps `D` finite in `f32`.
pub const MIN_GGX_ALPHA: f32 = 1e-3;

/// One face's glTF BSDF.
#[derive(Debug, Clone, PartialEq)]
pub struct GltfBsdf {
    /// `base·(1 − metallic)`: the diffuse base under the dielectric layer.
    diffuse: Vec3,
    /// `mix(0.04·s, base, metallic)`, s the dielectric layer's strength (KHR_materials_specular).
    f0: Vec3,
    /// Reflectance at grazing incidence, `mix(s, 1, metallic)`.
    f90: f32,
    /// The dielectric layer's F0 and F90, `0.04·s` and `s`.
    f0_d: f32,
    f90_d: f32,
    alpha: f32,
}

/// `(1 − c)⁵`, Schlick's weight, for `c` in [0, 1].
fn schlick_weight(c: f32) -> f32 {
    let m = (1.0 - c).clamp(0.0, 1.0);
    let m2 = m * m;
    m2 * m2 * m
}

impl GltfBsdf {
    pub fn new(mr: &MetalRoughness) -> Self {
        let metallic = mr.metallic.clamp(0.0, 1.0);
        let roughness = mr.roughness.clamp(0.0, 1.0);
        let base = mr.base_color.max(Vec3::ZERO);
        let s = mr.specular.clamp(0.0, 1.0);
        let f0_d = mr.dielectric_f0();
        Self {
            diffuse: base * (1.0 - metallic),
            f0: Vec3::splat(f0_d).lerp(base, metallic),
            f90: s + (1.0 - s) * metallic,
            f0_d,
            f90_d: s,
            alpha: (roughness * roughness).max(MIN_GGX_ALPHA),
        }
    }

    /// Schlick's Fresnel of the whole material at Schlick weight `w`.
    fn fresnel(&self, w: f32) -> Vec3 {
        self.f0 + (Vec3::splat(self.f90) - self.f0) * w
    }

    /// What the dielectric layer reflects at Schlick weight `w` (the rest reaches the base).
    fn dielectric_fresnel(&self, w: f32) -> f32 {
        self.f0_d + (self.f90_d - self.f0_d) * w
    }

    /// The albedo shown in the `albedo` AOV: what the BSDF reflects at normal incidence
    /// (F0 plus the diffuse base the dielectric layer lets through).
    pub fn albedo(&self) -> Vec3 {
        self.f0 + self.diffuse * (1.0 - self.f0_d)
    }

    /// `w` in the frame whose z axis is `n`.
    fn local(n: Vec3, w: Vec3) -> Vec3 {
        let (t, b) = basis(n);
        Vec3::new(w.dot(t), w.dot(b), w.dot(n))
    }

    /// `√(z² + α²(1 − z²))`, the term Smith's Λ contributes for a direction at cosine `z`.
    fn smith_root(&self, z: f32) -> f32 {
        let a2 = self.alpha * self.alpha;
        (z * z + a2 * (1.0 - z * z)).max(0.0).sqrt()
    }

    /// GGX's `D(h)` for a unit half vector in the local frame. The denominator is written with
    /// `h`'s tangential components, not `1 − (n·h)²`, which would cancel at small α.
    fn ggx_d(&self, h: Vec3) -> f32 {
        let a2 = self.alpha * self.alpha;
        let t = a2 * h.z * h.z + h.x * h.x + h.y * h.y;
        a2 / (PI * t * t)
    }

    /// Probability of sampling the specular lobe for `wo` at cosine `cos_o`: the lobes' shares
    /// of what they reflect at that angle (Fresnel at `n·v` for both).
    fn p_spec(&self, cos_o: f32) -> f32 {
        let s = schlick_weight(cos_o);
        let ws = self.fresnel(s).element_sum();
        let wd = self.diffuse.element_sum() * (1.0 - self.dielectric_fresnel(s));
        if wd > 0.0 { ws / (ws + wd) } else { 1.0 }
    }

    /// The diffuse and specular parts of `f`, local frame; zero unless both lie above.
    fn eval_local(&self, wo: Vec3, wi: Vec3) -> (Vec3, Vec3) {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return (Vec3::ZERO, Vec3::ZERO);
        }
        let h = (wo + wi).normalize_or_zero();
        if h == Vec3::ZERO {
            return (Vec3::ZERO, Vec3::ZERO);
        }
        let s = schlick_weight(wo.dot(h));
        let fd = self.diffuse * (FRAC_1_PI * (1.0 - self.dielectric_fresnel(s)));
        let v = 0.5 / (wi.z * self.smith_root(wo.z) + wo.z * self.smith_root(wi.z));
        let f = self.fresnel(s);
        (fd, f * (self.ggx_d(h) * v))
    }

    /// The mixture's solid-angle pdf, local frame.
    fn pdf_local(&self, wo: Vec3, wi: Vec3) -> f32 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        let h = (wo + wi).normalize_or_zero();
        if h == Vec3::ZERO {
            return 0.0;
        }
        let p = self.p_spec(wo.z);
        // G₁(v)·D(h)·max(0, v·h)/(n·v) over the Jacobian 4·(v·h): D / (2 (n·v + √…)).
        let ps = self.ggx_d(h) / (2.0 * (wo.z + self.smith_root(wo.z)));
        (1.0 - p) * wi.z * FRAC_1_PI + p * ps
    }

    /// A visible normal for `wo` (local frame, `wo.z > 0`), Heitz 2018's listing.
    fn sample_visible_normal(&self, wo: Vec3, u: [f32; 2]) -> Vec3 {
        let a = self.alpha;
        let vh = Vec3::new(a * wo.x, a * wo.y, wo.z).normalize();
        let len2 = vh.x * vh.x + vh.y * vh.y;
        let t1 = if len2 > 0.0 {
            Vec3::new(-vh.y, vh.x, 0.0) / len2.sqrt()
        } else {
            Vec3::X
        };
        let t2 = vh.cross(t1);
        let r = u[0].sqrt();
        let phi = 2.0 * PI * u[1];
        let (p1, p2) = (r * phi.cos(), r * phi.sin());
        let s = 0.5 * (1.0 + vh.z);
        let p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * p2;
        let nh = t1 * p1 + t2 * p2 + vh * (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt();
        Vec3::new(a * nh.x, a * nh.y, nh.z.max(0.0)).normalize_or_zero()
    }

    /// The diffuse and specular parts of `f(wo, wi)` around `n`.
    pub fn eval(&self, n: Vec3, wo: Vec3, wi: Vec3) -> (Vec3, Vec3) {
        self.eval_local(Self::local(n, wo), Self::local(n, wi))
    }

    /// Solid-angle pdf of [`GltfBsdf::sample`] returning `wi`.
    pub fn pdf(&self, n: Vec3, wo: Vec3, wi: Vec3) -> f32 {
        self.pdf_local(Self::local(n, wo), Self::local(n, wi))
    }

    /// Samples `wi`: `u_lobe` picks the lobe, `u` the direction. `None` where the sampled
    /// direction falls below the surface (a visible normal can reflect `wo` downwards).
    pub fn sample(&self, n: Vec3, wo: Vec3, u_lobe: f32, u: [f32; 2]) -> Option<BsdfSample> {
        let (t, b) = basis(n);
        let lo = Vec3::new(wo.dot(t), wo.dot(b), wo.dot(n));
        if lo.z <= 0.0 {
            return None;
        }
        let li = if u_lobe >= self.p_spec(lo.z) {
            cosine_hemisphere(Vec3::Z, u)
        } else {
            let h = self.sample_visible_normal(lo, u);
            2.0 * lo.dot(h) * h - lo
        };
        if li.z <= 0.0 {
            return None;
        }
        let pdf = self.pdf_local(lo, li);
        if !(pdf > 0.0 && pdf.is_finite()) {
            return None;
        }
        let (fd, fs) = self.eval_local(lo, li);
        Some(BsdfSample {
            wi: t * li.x + b * li.y + n * li.z,
            pdf,
            weight: (fd + fs) * (li.z / pdf),
        })
    }
}

#[cfg(test)]
#[path = "gltf_tests.rs"]
mod tests;
