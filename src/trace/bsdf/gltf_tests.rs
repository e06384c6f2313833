//! Tests of glTF's BSDF: directional albedo against an independent f64 quadrature
//! (tests/data/gltf-bsdf-albedo), white furnaces, and a chi-square test of the sampler
//! against its pdf.

use super::*;
use crate::trace::sampler::{Sampler, hash};

/// Rows `metallic, roughness, cos θo, albedo r g b` for base colour (1, 0.5, 0), computed by
/// tests/data/gltf-bsdf-albedo/albedo.py (numpy, Gauss-Legendre), not by this code.
const TABLE: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/gltf-bsdf-albedo/albedo.csv"
));

fn bsdf(base: Vec3, metallic: f32, roughness: f32) -> GltfBsdf {
    GltfBsdf::new(&MetalRoughness {
        base_color: base,
        metallic,
        roughness,
        specular: 1.0,
    })
}

fn wo(cos_o: f32) -> Vec3 {
    Vec3::new((1.0 - cos_o * cos_o).max(0.0).sqrt(), 0.0, cos_o)
}

/// Directional albedo by sampling the BSDF (QMC), with a per-channel standard error.
fn sampled_albedo(b: &GltfBsdf, wo: Vec3, count: u32) -> (Vec3, Vec3) {
    let (mut sum, mut sq) = ([0f64; 3], [0f64; 3]);
    for i in 0..count {
        let mut s = Sampler::new(3, i, 11);
        let (ul, u) = (s.next_1d(), s.next_2d());
        if let Some(x) = b.sample(Vec3::Z, wo, ul, u) {
            for c in 0..3 {
                let w = x.weight[c] as f64;
                sum[c] += w;
                sq[c] += w * w;
            }
        }
    }
    let n = count as f64;
    let mean = sum.map(|s| s / n);
    let se: Vec<f64> = (0..3)
        .map(|c| ((sq[c] / n - mean[c] * mean[c]).max(0.0) / n).sqrt())
        .collect();
    (
        Vec3::new(mean[0] as f32, mean[1] as f32, mean[2] as f32),
        Vec3::new(se[0] as f32, se[1] as f32, se[2] as f32),
    )
}

#[test]
fn albedo_matches_the_f64_quadrature_table() {
    let mut rows = 0;
    for line in TABLE
        .lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty())
    {
        let v: Vec<f32> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let (m, r, c) = (v[0], v[1], v[2]);
        let expected = Vec3::new(v[3], v[4], v[5]);
        let b = bsdf(Vec3::new(1.0, 0.5, 0.0), m, r);
        let (got, se) = sampled_albedo(&b, wo(c), 1 << 15);
        for k in 0..3 {
            let tol = 4.0 * se[k] + 1e-3;
            assert!(
                (got[k] - expected[k]).abs() <= tol,
                "metallic {m} roughness {r} cos {c} channel {k}: {} vs table {} (±{tol})",
                got[k],
                expected[k]
            );
        }
        rows += 1;
    }
    assert_eq!(rows, 48);
}

/// A white metal reflects at most what it receives, at every roughness and angle; as its
/// roughness goes to 0 it becomes a perfect mirror, which reflects all of it. (glTF's
/// dielectric `fresnel_mix` is not bounded so: a smooth white dielectric reflects 1.40 at
/// cos θ = 0.15 by the f64 table, and this code agrees with the table there.)
#[test]
fn white_furnace() {
    for r in [0.0, 0.1, 0.3, 0.6, 1.0] {
        for c in [1.0, 0.7, 0.4, 0.15, 0.03] {
            let (a, se) = sampled_albedo(&bsdf(Vec3::ONE, 1.0, r), wo(c), 1 << 14);
            assert!(a.x <= 1.0 + 4.0 * se.x + 1e-4, "roughness {r} cos {c}: {a}");
            assert_eq!(a.x, a.y);
            if r == 0.0 && c >= 0.4 {
                assert!((a.x - 1.0).abs() < 1e-3, "mirror at cos {c}: {a}");
            }
        }
    }
    // The dielectric layer alone (a black base) reflects its Fresnel share only.
    for r in [0.1, 0.5, 1.0] {
        for c in [1.0, 0.5, 0.1] {
            let (a, se) = sampled_albedo(&bsdf(Vec3::ZERO, 0.0, r), wo(c), 1 << 14);
            assert!(
                a.x <= 1.0 + 4.0 * se.x,
                "dielectric roughness {r} cos {c}: {a}"
            );
        }
    }
}

/// Uniform numbers from an integer hash: independent draws, as the chi-square test assumes
/// (the renderer's QMC points are too even for it).
fn uniform(k: u32) -> f32 {
    (hash(k) >> 8) as f32 / (1u32 << 24) as f32
}

/// The solid-angle pdf integrated over one cell of (cos θ, φ), by a midpoint rule.
fn cell_mass(b: &GltfBsdf, wo: Vec3, z: (f32, f32), phi: (f32, f32)) -> f64 {
    const K: usize = 12;
    let mut sum = 0.0f64;
    for i in 0..K {
        for j in 0..K {
            let zc = z.0 + (z.1 - z.0) * (i as f32 + 0.5) / K as f32;
            let pc = phi.0 + (phi.1 - phi.0) * (j as f32 + 0.5) / K as f32;
            let s = (1.0 - zc * zc).max(0.0).sqrt();
            let wi = Vec3::new(s * pc.cos(), s * pc.sin(), zc);
            sum += b.pdf(Vec3::Z, wo, wi) as f64;
        }
    }
    sum * ((z.1 - z.0) * (phi.1 - phi.0)) as f64 / (K * K) as f64
}

/// Pearson's chi-square of sampled directions in (cos θ, φ) cells against the pdf's mass in
/// each, plus one cell for samples that fall below the surface (the mass the pdf lacks): so
/// the pdf must integrate to 1 with them and match the sampler everywhere. Each sample's
/// weight must also be `f cos θ / pdf` with the evaluated `f` and `pdf`.
#[test]
fn sampler_matches_its_pdf_chi_square() {
    const NZ: usize = 16;
    const NP: usize = 24;
    const N: u32 = 120_000;
    let mut case = 0u32;
    for (m, r, c) in [
        (0.0, 0.3, 0.9),
        (0.0, 1.0, 0.3),
        (0.5, 0.6, 0.6),
        (1.0, 0.3, 0.25),
        (1.0, 0.6, 0.95),
    ] {
        case += 1;
        let b = bsdf(Vec3::new(0.9, 0.6, 0.3), m, r);
        let o = wo(c);
        let mut counts = vec![0u32; NZ * NP + 1];
        for i in 0..N {
            let k = (case * N + i) * 3;
            let u = [uniform(k + 1), uniform(k + 2)];
            let Some(x) = b.sample(Vec3::Z, o, uniform(k), u) else {
                counts[NZ * NP] += 1;
                continue;
            };
            let pdf = b.pdf(Vec3::Z, o, x.wi);
            assert!((x.pdf - pdf).abs() <= 1e-4 * pdf, "{} vs {pdf}", x.pdf);
            let (fd, fs) = b.eval(Vec3::Z, o, x.wi);
            let w = (fd + fs) * (x.wi.z / pdf);
            assert!((x.weight - w).abs().max_element() <= 1e-4 * w.max_element().max(1.0));
            let zi = ((x.wi.z * NZ as f32) as usize).min(NZ - 1);
            let phi = x.wi.y.atan2(x.wi.x).rem_euclid(2.0 * PI);
            let pi = ((phi / (2.0 * PI) * NP as f32) as usize).min(NP - 1);
            counts[zi * NP + pi] += 1;
        }
        let mut expected = vec![0f64; NZ * NP + 1];
        for zi in 0..NZ {
            for pi in 0..NP {
                let z = (zi as f32 / NZ as f32, (zi + 1) as f32 / NZ as f32);
                let p = (
                    2.0 * PI * pi as f32 / NP as f32,
                    2.0 * PI * (pi + 1) as f32 / NP as f32,
                );
                expected[zi * NP + pi] = cell_mass(&b, o, z, p) * N as f64;
            }
        }
        let above: f64 = expected.iter().sum::<f64>() / N as f64;
        assert!(
            above <= 1.0 + 2e-3,
            "pdf integrates to {above} above the surface"
        );
        expected[NZ * NP] = (1.0 - above).max(0.0) * N as f64;
        // Pool cells expected to hold fewer than 5 samples, as Pearson's test requires.
        let (mut chi2, mut dof, mut pool_o, mut pool_e) = (0.0f64, 0i32, 0.0f64, 0.0f64);
        for (&o, &e) in counts.iter().zip(&expected) {
            if e < 5.0 {
                pool_o += o as f64;
                pool_e += e;
            } else {
                chi2 += (o as f64 - e).powi(2) / e;
                dof += 1;
            }
        }
        if pool_e > 0.0 {
            chi2 += (pool_o - pool_e).powi(2) / pool_e.max(5.0);
            dof += 1;
        }
        dof -= 1;
        // Wilson–Hilferty: the chi-square quantile at p = 10⁻³ (z = 3.09).
        let k = dof as f64;
        let limit = k * (1.0 - 2.0 / (9.0 * k) + 3.09 * (2.0 / (9.0 * k)).sqrt()).powi(3);
        assert!(
            chi2 < limit,
            "metallic {m} roughness {r} cos {c}: chi² {chi2:.1} over {dof} dof (limit {limit:.1})"
        );
    }
}

/// KHR_materials_specular's factor 0 leaves exactly the Lambertian base: `base/π` for every
/// pair of directions, nothing specular, and the sampler's weight is the base colour.
#[test]
fn specular_factor_zero_is_lambertian() {
    let base = Vec3::new(0.8, 0.5, 0.2);
    let b = GltfBsdf::new(&MetalRoughness {
        base_color: base,
        metallic: 0.0,
        roughness: 0.2,
        specular: 0.0,
    });
    assert_eq!(b.albedo(), base);
    for (cos_o, cos_i) in [(1.0, 1.0), (0.9, 0.3), (0.2, 0.95), (0.05, 0.05)] {
        let wi = Vec3::new(-(1.0f32 - cos_i * cos_i).sqrt(), 0.0, cos_i);
        let (diffuse, specular) = b.eval(Vec3::Z, wo(cos_o), wi);
        assert!(
            diffuse.abs_diff_eq(base * std::f32::consts::FRAC_1_PI, 1e-6),
            "{diffuse} at {cos_o}, {cos_i}"
        );
        assert_eq!(specular, Vec3::ZERO);
    }
    let (albedo, se) = sampled_albedo(&b, wo(0.3), 4096);
    assert!(
        (albedo - base).abs().max_element() < 4.0 * se.max_element() + 1e-3,
        "{albedo}"
    );
}
