//! Determinism, stopping rules, options, errors and numerical stress.

#[path = "trace_support/mod.rs"]
mod common;

use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use common::*;
use glam::{Mat4, Vec3};
use illum::scene::{Attenuation, Camera, Material, Mesh, Scene, SpecularModel};
use illum::trace::{StopReason, TraceError, TraceOptions, render};
use proptest::prelude::*;

fn opts(scene: &Scene, spp: u32) -> TraceOptions {
    let mut o = TraceOptions::from_scene(scene);
    o.spp = spp;
    o
}

#[test]
fn images_are_bit_identical_for_any_thread_count() {
    let scene = cbox_scene(48);
    let mut o = opts(&scene, 8);
    o.adaptive = Some(0.05);
    o.threads = Some(1);
    let a = render(&scene, &o).expect("render");
    o.threads = Some(2);
    let b = render(&scene, &o).expect("render");
    assert_eq!(a.rendered, b.rendered);
    o.seed = 1;
    let c = render(&scene, &o).expect("render");
    assert_ne!(a.rendered.color, c.rendered.color, "the seed must matter");
}

#[test]
fn stops_on_cancel_time_budget_and_target_error() {
    let scene = cbox_scene(32);
    let mut o = opts(&scene, 1000);
    o.cancel = Some(Arc::new(AtomicBool::new(true)));
    let out = render(&scene, &o).expect("render");
    assert_eq!(out.stats.stop, StopReason::Cancelled);
    // Cancelled before it starts, it traces nothing (it no longer waits for a pass's end;
    // tests/render_limits.rs cancels in the middle of one).
    assert_eq!(
        (out.stats.spp_min, out.stats.spp_max, out.stats.paths),
        (0, 0, 0),
        "stops at once"
    );

    let mut o = opts(&scene, 0);
    o.time_budget = Some(Duration::from_millis(300));
    let out = render(&scene, &o).expect("render");
    assert_eq!(out.stats.stop, StopReason::TimeBudget);
    assert!(
        out.stats.time < Duration::from_millis(1500),
        "{:?}",
        out.stats.time
    );

    let mut o = opts(&scene, 0);
    o.target_error = Some(0.01);
    let out = render(&scene, &o).expect("render");
    assert_eq!(out.stats.stop, StopReason::TargetError);
    assert!(out.stats.rel_error <= 0.01);
    assert!(out.stats.spp_max > 1);
}

#[test]
fn adaptive_sampling_stops_converged_pixels_early() {
    let scene = cbox_scene(32);
    let mut o = opts(&scene, 128);
    o.adaptive = Some(0.05);
    let out = render(&scene, &o).expect("render");
    // The light and the dark background converge at once; the walls keep sampling.
    assert!(
        out.stats.spp_min < 32 && out.stats.spp_max == 128,
        "{:?}",
        out.stats
    );
    assert!(out.stats.spp_mean < 128.0);
}

#[test]
fn firefly_clamp_bounds_every_pixel_and_aovs_are_complete() {
    let scene = cbox_scene(16);
    let mut o = opts(&scene, 4);
    o.clamp = Some(0.5);
    let out = render(&scene, &o).expect("render");
    assert!(
        out.rendered
            .color
            .pixels
            .iter()
            .all(|p| p.truncate().max_element() <= 0.5 + 1e-6)
    );
    let names: Vec<_> = out
        .rendered
        .layers
        .iter()
        .map(|l| l.name.as_str())
        .collect();
    assert_eq!(
        names,
        [
            "direct",
            "indirect",
            "albedo",
            "normal",
            "normal_eye",
            "position",
            "position_eye",
            "depth",
            "variance",
            "samples"
        ]
    );
    for l in &out.rendered.layers {
        assert_eq!(l.data.len(), l.channels.len() * 256, "{}", l.name);
        assert!(l.data.iter().all(|v| v.is_finite()), "{}", l.name);
    }
}

#[test]
fn bad_options_and_geometry_are_errors_not_panics() {
    let mut scene = cbox_scene(8);
    let mut o = opts(&scene, 0);
    assert!(matches!(
        render(&scene, &o),
        Err(TraceError::Invalid { option: "spp", .. })
    ));
    o.spp = 1;
    o.max_depth = 0;
    assert!(matches!(
        render(&scene, &o),
        Err(TraceError::Invalid { .. })
    ));
    o.max_depth = 4;
    let mut mesh = (*scene.objects[0].mesh).clone();
    mesh.positions[0].x = f32::NAN;
    scene.objects[0].mesh = Arc::new(mesh);
    let err = render(&scene, &o).expect_err("NaN vertex");
    assert!(err.to_string().contains(&scene.objects[0].name), "{err}");
}

fn scaled_cbox(size: u32, s: f32) -> Scene {
    let mut scene = cbox_scene(size);
    for o in &mut scene.objects {
        o.transform = Mat4::from_scale(Vec3::splat(s));
    }
    scene.camera = Camera::LookAt {
        eye: Vec3::new(0.0, 1.0, 3.9) * s,
        target: Vec3::new(0.0, 1.0, 0.0) * s,
        up: Vec3::Y,
        fovy_deg: 39.3077,
        near: 0.01 * s,
        far: 100.0 * s,
    };
    scene
}

#[test]
fn no_acne_or_leaks_at_scene_scales_from_1e_minus_4_to_1e5() {
    // Radiance does not depend on scale: the same samples must give the same image.
    let base = render(&scaled_cbox(32, 1.0), &opts(&scaled_cbox(32, 1.0), 16)).expect("render");
    for s in [1e-4, 1e-2, 1e3, 1e5] {
        let scene = scaled_cbox(32, s);
        let out = render(&scene, &opts(&scene, 16)).expect("render");
        let (a, b) = (
            mean_rgb(&out.rendered.color),
            mean_rgb(&base.rendered.color),
        );
        assert!(
            ((a - b).abs() / b).max_element() < 0.01,
            "scale {s}: {a} vs {b}"
        );
        let e = rmse(&out.rendered.color, &base.rendered.color);
        assert!(e < 0.01, "scale {s}: RMSE {e} against scale 1");
    }
}

/// A messy scene at scale `s`: a box seen from inside, coplanar and overlapping triangles, a
/// degenerate triangle, a glossy sphere, a point light lying on the floor and one inside a wall.
fn stress_scene(s: f32, shininess: f32, albedo: f32, model: SpecularModel) -> Scene {
    let cam = Camera::LookAt {
        eye: Vec3::new(0.1, 0.5, 0.2) * s,
        target: Vec3::new(0.0, 0.3, -1.0) * s,
        up: Vec3::Y,
        fovy_deg: 80.0,
        near: 1e-3 * s,
        far: 10.0 * s,
    };
    let mut scene = empty_scene(12, 10, cam);
    scene.light_model.specular_model = model;
    let glossy = Material {
        diffuse: Vec3::splat(albedo * 0.5),
        specular: Vec3::splat(albedo * 0.5),
        shininess,
        ..lambert(Vec3::ZERO, Vec3::ZERO)
    };
    let white = lambert(Vec3::splat(albedo), Vec3::ZERO);
    let mut add = |name: &str, mut mesh: Mesh, m: Material| {
        for p in &mut mesh.positions {
            *p *= s;
        }
        scene.objects.push(object(name, mesh, m));
    };
    add("floor", floor(1.0, 0.0), white.clone());
    add("floor-again", floor(1.0, 0.0), glossy.clone());
    add("overlap", floor(0.5, 0.0), white.clone());
    add("ceiling", floor(1.0, 1.0), white.clone());
    add("sphere", sphere(0.3, 8, 16, false), glossy.clone());
    add(
        "sliver",
        Mesh {
            positions: vec![
                Vec3::ZERO,
                Vec3::new(0.5, 0.5, 0.0),
                Vec3::new(1.0, 1.0, 0.0),
            ],
            normals: vec![Vec3::Z; 3],
            uvs: None,
            colors: None,
            indices: vec![[0, 1, 2], [0, 0, 0]],
        },
        white,
    );
    add(
        "lamp",
        floor(0.05, 0.9),
        lambert(Vec3::ZERO, Vec3::splat(10.0)),
    );
    let mut on_floor = point_light(Vec3::new(0.2, 0.0, -0.3) * s, Vec3::ONE);
    on_floor.specular = Vec3::ONE;
    on_floor.attenuation = Attenuation {
        constant: 1.0,
        linear: 0.0,
        quadratic: 1.0 / (s * s),
    };
    scene.lights.push(on_floor);
    scene
        .lights
        .push(point_light(Vec3::new(0.0, 1.0, 0.0) * s, Vec3::splat(0.5)));
    scene
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]
    #[test]
    fn stress_scenes_give_finite_images_and_drop_nothing(
        log_scale in -4.0f32..5.0,
        log_shininess in -1.0f32..6.0,
        albedo in prop::sample::select(vec![0.0f32, 0.5, 1.0]),
        blinn in any::<bool>(),
    ) {
        let model = if blinn { SpecularModel::Blinn } else { SpecularModel::Phong };
        let shininess = if log_shininess < 0.0 { 0.0 } else { 10f32.powf(log_shininess) };
        let scene = stress_scene(10f32.powf(log_scale), shininess, albedo, model);
        let mut o = opts(&scene, 2);
        o.max_depth = 8;
        let out = render(&scene, &o).expect("render");
        prop_assert_eq!(out.stats.dropped_samples, 0);
        prop_assert!(out.rendered.color.pixels.iter().all(|p| p.is_finite()));
    }
}
