//! The path tracer's spot models against analytic direct lighting: a Lambertian plane under a
//! glTF spot (KHR_lights_punctual's smooth cone), integrated per pixel in f64, and directional
//! lights whose cone (OpenGL applies it at `w = 0` too) scales or removes them.

#[path = "trace_support/mod.rs"]
mod common;

use common::*;
use glam::{DVec3, DVec4, Vec3};
use illum::scene::{Attenuation, Camera, Light, Scene, Spot, SpotFalloff};
use illum::trace::{GlobalRender, TraceOptions, render};

fn run(scene: &Scene, spp: u32) -> GlobalRender {
    let mut opts = TraceOptions::from_scene(scene);
    opts.spp = spp;
    // Direct lighting only: the plane sees no other surface anyway.
    opts.max_depth = 2;
    let out = render(scene, &opts).expect("render");
    assert_eq!(out.stats.dropped_samples, 0);
    out
}

fn stage() -> Scene {
    let cam = Camera::LookAt {
        eye: Vec3::new(0.0, 2.5, 2.5),
        target: Vec3::new(0.0, 0.0, 0.0),
        up: Vec3::Y,
        fovy_deg: 55.0,
        near: 0.1,
        far: 10.0,
    };
    let mut s = empty_scene(32, 32, cam);
    s.objects.push(object(
        "plane",
        floor(50.0, 0.0),
        lambert(Vec3::splat(0.6), Vec3::ZERO),
    ));
    s
}

/// glTF's falloff, written from the KHR_lights_punctual README (in f64, angles in degrees).
fn gltf_falloff(cos_theta: f64, inner_deg: f64, outer_deg: f64) -> f64 {
    let (ci, co) = (inner_deg.to_radians().cos(), outer_deg.to_radians().cos());
    let t = ((cos_theta - co) / (ci - co)).clamp(0.0, 1.0);
    t * t
}

/// The exact box-filtered direct term of the plane `y = 0` (K_d = 0.6) under a point light of
/// radiant intensity `π·I` at `light` with an angular factor `spot(cos θ)`, by integrating each
/// pixel on a 16x16 grid.
fn plane_reference(
    s: &Scene,
    light: DVec3,
    intensity: f64,
    spot: impl Fn(DVec3) -> f64,
) -> Vec<f64> {
    let (w, h) = (s.settings.width, s.settings.height);
    let inv = (s.camera.projection(s.settings.aspect()).as_dmat4() * s.camera.view().as_dmat4())
        .inverse();
    let k = 16;
    let mut out = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let mut acc = 0.0;
            for j in 0..k {
                for i in 0..k {
                    let nx = 2.0 * (x as f64 + (i as f64 + 0.5) / k as f64) / w as f64 - 1.0;
                    let ny = 1.0 - 2.0 * (y as f64 + (j as f64 + 0.5) / k as f64) / h as f64;
                    let a = inv * DVec4::new(nx, ny, -1.0, 1.0);
                    let b = inv * DVec4::new(nx, ny, 0.0, 1.0);
                    let (a, b) = (a.truncate() / a.w, b.truncate() / b.w);
                    let d = b - a;
                    let p = a + (-a.y / d.y) * d;
                    let l = light - p;
                    let r2 = l.length_squared();
                    let wi = l / r2.sqrt();
                    acc += 0.6 * intensity * spot(wi) * wi.y / r2;
                }
            }
            out.push(acc / (k * k) as f64);
        }
    }
    out
}

#[test]
fn plane_under_a_gltf_spot_matches_the_exact_direct_term_per_pixel() {
    let mut s = stage();
    let lp = Vec3::new(0.2, 1.8, -0.1);
    let axis = Vec3::new(0.15, -1.0, 0.1).normalize();
    let (inner, outer) = (15.0f32, 40.0f32);
    s.lights.push(Light {
        attenuation: Attenuation {
            constant: 0.0,
            linear: 0.0,
            quadratic: 1.0,
        },
        spot: Spot {
            direction: axis,
            cutoff_deg: outer,
            exponent: 0.0,
            falloff: SpotFalloff::Smooth { inner_deg: inner },
        },
        ..point_light(lp, Vec3::splat(4.0))
    });
    let out = run(&s, 64);
    let axis = axis.as_dvec3();
    let expected = plane_reference(&s, lp.as_dvec3(), 4.0, |wi| {
        gltf_falloff((-wi).dot(axis), inner as f64, outer as f64)
    });
    let (mut lit, mut worst) = (0, 0.0f64);
    for (p, e) in out.rendered.color.pixels.iter().zip(&expected) {
        // Pixels the cone's edge crosses are partly lit: compare them absolutely.
        let err = (p.x as f64 - e).abs() / e.max(0.05);
        worst = worst.max(err);
        lit += (*e > 0.05) as usize;
        assert_eq!(p.x, p.y);
    }
    eprintln!("{lit} pixels lit, worst relative error {worst:.5}");
    assert!(lit > 200, "only {lit} pixels lit");
    assert!(worst < 0.005, "worst relative error {worst}");
}

#[test]
fn a_directional_light_is_scaled_by_its_cone() {
    let s = stage();
    let from = Vec3::new(0.0, 1.0, 0.0);
    // The cone's axis 12° off the light's direction of travel (−y).
    let a = 12f32.to_radians();
    let axis = Vec3::new(a.sin(), -a.cos(), 0.0);
    let with_spot = |cutoff_deg: f32, exponent: f32, falloff: SpotFalloff| Light {
        position: from.extend(0.0),
        spot: Spot {
            direction: axis,
            cutoff_deg,
            exponent,
            falloff,
        },
        ..point_light(Vec3::ZERO, Vec3::splat(0.5))
    };
    let cos12 = 12f64.to_radians().cos();
    let (ci, co) = (5f64.to_radians().cos(), 20f64.to_radians().cos());
    let t = (cos12 - co) / (ci - co);
    for (light, factor) in [
        (with_spot(180.0, 0.0, SpotFalloff::Exponent), 1.0),
        (with_spot(30.0, 4.0, SpotFalloff::Exponent), cos12.powi(4)),
        (with_spot(10.0, 0.0, SpotFalloff::Exponent), 0.0),
        (
            with_spot(20.0, 0.0, SpotFalloff::Smooth { inner_deg: 5.0 }),
            t * t,
        ),
    ] {
        let mut s = s.clone();
        s.lights = vec![light];
        let out = run(&s, 1);
        // Irradiance π·0.5 from straight above on K_d = 0.6: radiance 0.6·0.5 = 0.3 · factor.
        let expected = 0.3 * factor;
        for p in &out.rendered.color.pixels {
            assert!(
                (p.x as f64 - expected).abs() < 1e-6,
                "{} vs {expected}",
                p.x
            );
        }
    }
}
