//! Smaller features: no shadow rays where a light cannot contribute, two-sided materials and
//! emission, unlit mode, dropped non-finite samples.

#[path = "trace_support/mod.rs"]
mod common;

use common::*;
use glam::{Vec3, Vec4};
use illum::scene::{Camera, Light, Scene, Spot};
use illum::trace::{GlobalRender, TraceOptions, render};

fn above() -> Camera {
    Camera::LookAt {
        eye: Vec3::new(0.0, 2.0, 0.5),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fovy_deg: 40.0,
        near: 0.1,
        far: 10.0,
    }
}

fn below() -> Camera {
    Camera::LookAt {
        eye: Vec3::new(0.0, -2.0, 0.5),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fovy_deg: 40.0,
        near: 0.1,
        far: 10.0,
    }
}

fn run(scene: &Scene, spp: u32, max_depth: u32) -> GlobalRender {
    let mut o = TraceOptions::from_scene(scene);
    o.spp = spp;
    o.max_depth = max_depth;
    render(scene, &o).expect("render")
}

fn plane_scene(camera: Camera) -> Scene {
    let mut s = empty_scene(8, 8, camera);
    s.objects.push(object(
        "plane",
        floor(20.0, 0.0),
        lambert(Vec3::splat(0.5), Vec3::ZERO),
    ));
    s
}

#[test]
fn no_shadow_ray_towards_lights_that_cannot_contribute() {
    // Direct lighting only: each path traces its camera ray and one BSDF ray (to find
    // emission); a light adds one shadow ray per path only where it can light the point.
    let mut s = plane_scene(above());
    s.lights
        .push(point_light(Vec3::new(0.0, -1.0, 0.0), Vec3::ONE)); // below the plane
    s.lights.push(Light {
        diffuse: Vec3::ONE,
        position: Vec4::new(0.0, 1.0, 0.0, 1.0),
        spot: Spot {
            direction: Vec3::Y, // pointing away from the plane
            cutoff_deg: 30.0,
            exponent: 0.0,
            ..Spot::default()
        },
        ..Light::default()
    });
    let out = run(&s, 4, 2);
    assert_eq!(out.stats.rays, 2 * out.stats.paths);
    assert!(
        out.rendered
            .color
            .pixels
            .iter()
            .all(|p| p.truncate() == Vec3::ZERO)
    );
    s.lights
        .push(point_light(Vec3::new(0.0, 1.0, 0.0), Vec3::ONE));
    let out = run(&s, 4, 2);
    assert_eq!(out.stats.rays, 3 * out.stats.paths);
}

#[test]
fn two_sided_lighting_uses_the_back_material_and_back_emission() {
    let mut s = plane_scene(below());
    s.lights
        .push(point_light(Vec3::new(0.0, -1.0, 0.0), Vec3::ONE));
    s.objects[0].material.front = lambert(Vec3::new(0.8, 0.0, 0.0), Vec3::new(0.0, 0.0, 0.5));
    s.objects[0].material.back = lambert(Vec3::new(0.0, 0.8, 0.0), Vec3::new(0.0, 0.0, 0.25));
    // One-sided: the front material lights the back face too; emission is front-side only.
    let one = mean_rgb(&run(&s, 4, 2).rendered.color);
    assert!(one.x > 0.1 && one.y == 0.0 && one.z == 0.0, "{one}");
    s.light_model.two_sided = true;
    let two = mean_rgb(&run(&s, 4, 2).rendered.color);
    assert!(two.x == 0.0 && two.y > 0.1, "{two}");
    assert!((two.z - 0.25).abs() < 1e-6, "back emission: {two}");
    assert!(
        (two.y - one.x).abs() < 1e-6,
        "same light, same albedo: {two} vs {one}"
    );
}

#[test]
fn lighting_off_shows_the_unlit_front_diffuse_colour() {
    let mut s = plane_scene(above());
    s.light_model.lighting = false;
    s.objects[0].material.front.diffuse = Vec3::new(0.1, 0.2, 0.3);
    let out = run(&s, 2, 8);
    for p in &out.rendered.color.pixels {
        assert!(
            (p.truncate() - Vec3::new(0.1, 0.2, 0.3)).length() < 1e-6,
            "{p}"
        );
    }
}

#[test]
fn non_finite_samples_are_dropped_counted_and_never_reach_the_image() {
    let mut s = plane_scene(above());
    s.objects[0].material.front.emission = Vec3::splat(f32::INFINITY);
    let out = run(&s, 4, 2);
    assert_eq!(out.stats.dropped_samples, out.stats.paths);
    assert!(out.rendered.color.pixels.iter().all(|p| p.is_finite()));
    for l in &out.rendered.layers {
        assert!(l.data.iter().all(|v| v.is_finite()), "{}", l.name);
    }
}
