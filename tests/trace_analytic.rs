//! Analytic answers in the style of pbrt-v4's integrator tests: furnaces, a point light inside
//! a sphere, and the exact direct term on a plane.

#[path = "trace_support/mod.rs"]
mod common;

use common::*;
use glam::{DVec3, Vec3};
use illum::image::{SAMPLE_COUNT_LAYER, SAMPLE_VARIANCE_LAYER};
use illum::scene::{Attenuation, Camera, Scene, Shading};
use illum::trace::{GlobalRender, TraceOptions, render};

fn inside_camera() -> Camera {
    Camera::LookAt {
        eye: Vec3::new(0.0, 0.0, 0.3),
        target: Vec3::new(0.2, -0.1, -1.0),
        up: Vec3::Y,
        fovy_deg: 60.0,
        near: 0.01,
        far: 10.0,
    }
}

/// A flat-shaded closed sphere seen from inside (front faces inward), albedo `rho`,
/// emission `e`. Flat shading: with interpolated normals a polygonal furnace is not closed
/// under reflection, and the answer would depend on the tessellation.
fn furnace(rho: f32, e: f32, stacks: u32) -> Scene {
    let mut s = empty_scene(16, 16, inside_camera());
    let mut o = object(
        "furnace",
        sphere(1.0, stacks, 2 * stacks, true),
        lambert(Vec3::splat(rho), Vec3::splat(e)),
    );
    o.shading = Some(Shading::Flat);
    s.objects.push(o);
    s
}

fn run(scene: &Scene, spp: u32, max_depth: u32) -> GlobalRender {
    let mut opts = TraceOptions::from_scene(scene);
    opts.spp = spp;
    opts.max_depth = max_depth;
    let out = render(scene, &opts).expect("render");
    assert_eq!(out.stats.dropped_samples, 0);
    out
}

/// The mean within 1 % of `expected`, and every pixel within noise: 5 standard errors of its
/// mean (the variance layer over the sample count) plus `tol` relative for what the variance
/// cannot see.
fn assert_uniform(out: &GlobalRender, expected: f32, tol: f32) {
    let m = mean_rgb(&out.rendered.color);
    assert!(
        (m.x / expected - 1.0).abs() < 0.01,
        "mean {m}, expected {expected}"
    );
    let var = &out.rendered.layer(SAMPLE_VARIANCE_LAYER).expect("variance");
    let samples = &out.rendered.layer(SAMPLE_COUNT_LAYER).expect("samples");
    for (i, p) in out.rendered.color.pixels.iter().enumerate() {
        let sigma = (var.data[3 * i] / samples.data[i]).sqrt();
        let err = (p.x - expected).abs();
        assert!(
            err <= 5.0 * sigma + tol * expected,
            "pixel {i}: {p} ± {sigma}, expected {expected}"
        );
    }
}

#[test]
fn white_furnace_gives_emission_over_one_minus_albedo() {
    for rho in [0.3f32, 0.5, 0.8] {
        // 64 spp: below that, Russian roulette's rare long paths make the per-pixel variance
        // estimate itself unreliable.
        let out = run(&furnace(rho, 0.5, 12), 64, 1000);
        assert_uniform(&out, 0.5 / (1.0 - rho), 0.01);
    }
}

#[test]
fn albedo_one_furnace_adds_exactly_one_emission_per_segment() {
    // With albedo 1 nothing is absorbed: a path of at most D segments gathers D·E, and never
    // more (energy is not created). max_depth 1 shows only the emission.
    for depth in [1u32, 2, 5] {
        let out = run(&furnace(1.0, 0.25, 12), 8, depth);
        assert_uniform(&out, 0.25 * depth as f32, 0.01);
    }
}

#[test]
fn point_light_of_intensity_pi_inside_a_sphere_of_albedo_half_gives_radiance_one() {
    // Radiant intensity π: an OpenGL light of diffuse 1 with inverse-square attenuation.
    let mut s = furnace(0.5, 0.0, 48);
    let mut light = point_light(Vec3::ZERO, Vec3::ONE);
    light.attenuation = Attenuation {
        constant: 0.0,
        linear: 0.0,
        quadratic: 1.0,
    };
    s.lights.push(light);
    // The tessellated sphere's faces lie slightly inside radius 1: the direct term K_d/π·π·
    // cos θ/r² varies by ±0.2 % over a face of a 48x96 sphere, hence the 0.5 % per pixel.
    let out = run(&s, 32, 1000);
    assert_uniform(&out, 1.0, 0.005);
    // Direct lighting alone: K_d/π · π / r² = 0.5.
    let out = run(&s, 4, 2);
    assert_uniform(&out, 0.5, 0.005);
}

/// The exact box-filtered direct term of a Lambertian plane `y = 0` under a point light, by
/// integrating each pixel on a 16x16 grid in f64.
fn plane_reference(s: &Scene, light: DVec3, kd: f64, intensity: f64) -> Vec<f64> {
    let (w, h) = (s.settings.width, s.settings.height);
    let inv = (s.camera.projection(s.settings.aspect()).as_dmat4() * s.camera.view().as_dmat4())
        .inverse();
    let mut out = Vec::new();
    let k = 16;
    for y in 0..h {
        for x in 0..w {
            let mut acc = 0.0;
            for j in 0..k {
                for i in 0..k {
                    let nx = 2.0 * (x as f64 + (i as f64 + 0.5) / k as f64) / w as f64 - 1.0;
                    let ny = 1.0 - 2.0 * (y as f64 + (j as f64 + 0.5) / k as f64) / h as f64;
                    let a = inv * glam::DVec4::new(nx, ny, -1.0, 1.0);
                    let b = inv * glam::DVec4::new(nx, ny, 0.0, 1.0);
                    let (a, b) = (a.truncate() / a.w, b.truncate() / b.w);
                    let d = b - a;
                    let t = -a.y / d.y;
                    let p = a + t * d;
                    let l = light - p;
                    let r2 = l.length_squared();
                    acc += kd * intensity * (l.y / r2.sqrt()) / r2;
                }
            }
            out.push(acc / (k * k) as f64);
        }
    }
    out
}

#[test]
fn plane_under_a_point_light_matches_the_exact_direct_term_per_pixel() {
    let cam = Camera::LookAt {
        eye: Vec3::new(0.0, 2.0, 2.0),
        target: Vec3::new(0.0, 0.0, 0.0),
        up: Vec3::Y,
        fovy_deg: 50.0,
        near: 0.1,
        far: 10.0,
    };
    let mut s = empty_scene(24, 24, cam);
    s.objects.push(object(
        "plane",
        floor(50.0, 0.0),
        lambert(Vec3::splat(0.6), Vec3::ZERO),
    ));
    let lp = Vec3::new(0.3, 1.0, -0.2);
    let mut light = point_light(lp, Vec3::splat(2.0));
    light.attenuation = Attenuation {
        constant: 0.0,
        linear: 0.0,
        quadratic: 1.0,
    };
    s.lights.push(light);
    let out = run(&s, 64, 8);
    let expected = plane_reference(&s, lp.as_dvec3(), 0.6, 2.0);
    for (p, e) in out.rendered.color.pixels.iter().zip(&expected) {
        assert!(((p.x as f64) / e - 1.0).abs() < 0.005, "{} vs {e}", p.x);
        assert_eq!(p.x, p.y);
    }
}
