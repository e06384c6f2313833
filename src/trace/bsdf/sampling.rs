//! Sampling pieces shared by the Phong lobes of [`super::Bsdf`] and glTF's BSDF
//! ([`super::gltf`]): an orthonormal basis, directions around an axis, the cosine-weighted
//! hemisphere and the sample both return.

use std::f32::consts::PI;

use glam::Vec3;

/// A sampled direction with the pdf of the whole mixture.
#[derive(Debug, Clone, Copy)]
pub struct BsdfSample {
    pub wi: Vec3,
    pub pdf: f32,
    /// `f·cos θ / pdf`, the factor the sample puts on a path's throughput.
    pub weight: Vec3,
}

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
pub(super) fn around(axis: Vec3, cos_t: f32, u: f32) -> Vec3 {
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
/// ([`crate::trace::lanes`]) evaluates the same polynomials in the same order.
pub const SIN_TAYLOR: [f32; 5] = [1.0, -1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0, 1.0 / 362_880.0];
pub const COS_TAYLOR: [f32; 6] = [
    1.0,
    -0.5,
    1.0 / 24.0,
    -1.0 / 720.0,
    1.0 / 40_320.0,
    -1.0 / 3_628_800.0,
];

#[cfg(test)]
mod tests {
    use super::*;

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
        let r = |k: u32| crate::trace::sampler::hash(k) as f32 / u32::MAX as f32;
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
}
