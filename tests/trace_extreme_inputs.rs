//! Extreme but valid inputs to the path tracer, through the scene loader: cameras whose near
//! plane or field of view sit at f32's limits, and lights at (or from) near-infinite distances,
//! against the f64 lighting equation of `illum::shading`.

#[path = "trace_support/mod.rs"]
mod common;

use std::path::Path;

use glam::{DVec3, Vec3, Vec4};
use illum::scene::{Attenuation, Camera, Light, Scene, parse_scene};
use illum::shading::{LightingEnv, shade_eye};
use illum::trace::{TraceOptions, render};

/// A grey floor under a directional light, seen from above, with the given camera keys.
fn camera_scene(camera: &str) -> String {
    format!(
        r#"
[camera]
eye = [0.0, 3.0, 4.0]
target = [0.0, 0.0, 0.0]
{camera}

[[light]]
position = [-1.0, 3.0, 2.0, 0.0]

[[object]]
mesh = {{ kind = "plane", size = 10.0 }}
material = {{ diffuse = [0.5, 0.5, 0.5], specular = [0.0, 0.0, 0.0] }}

[[object]]
mesh = {{ kind = "sphere" }}
material = "brass"

[render]
width = 16
height = 16
"#
    )
}

fn load(text: &str) -> Result<Scene, String> {
    parse_scene(text, Path::new("extreme.toml")).map_err(|e| e.to_string())
}

fn trace(scene: &Scene) -> illum::image::Image {
    let mut o = TraceOptions::from_scene(scene);
    o.spp = 2;
    o.max_depth = 2;
    render(scene, &o).expect("render").rendered.color
}

/// Near planes at 1e-20, 1e-30 and f32's smallest number render what a near plane of 0.01
/// renders (the sphere and floor lie far beyond all of them).
#[test]
fn tiny_near_planes_render_the_scene() {
    let reference = trace(&load(&camera_scene("fovy = 40.0\nnear = 0.01")).unwrap());
    assert!(
        common::mean_rgb(&reference).x > 0.05,
        "the reference is lit"
    );
    for near in ["1e-20", "1e-30", "1e-45"] {
        let scene = load(&camera_scene(&format!("fovy = 40.0\nnear = {near}"))).unwrap();
        let img = trace(&scene);
        let worst = img
            .pixels
            .iter()
            .zip(&reference.pixels)
            .map(|(a, b)| (*a - *b).abs().max_element())
            .fold(0.0f32, f32::max);
        assert!(worst < 1e-3, "near = {near}: differs by {worst}");
    }
}

/// Cameras with no finite f32 projection are refused by name, not traced.
#[test]
fn cameras_without_a_finite_projection_are_errors_naming_the_field() {
    for (keys, field) in [
        ("fovy = 1e-45", "camera.fovy"),
        ("fovy = 1e-38", "camera.fovy"),
        ("fovy = 1e-36", "camera.fovy"),
        ("far = 3e38", "camera.far"),
        ("near = 1e-45\nfar = 1e-40", "camera.far"),
        ("near = 1e-45\nfar = 1e-30", "camera.near"),
    ] {
        let err = load(&camera_scene(keys)).expect_err(keys);
        assert!(
            err.contains("extreme.toml") && err.contains(field),
            "{keys}: {err}"
        );
    }
    // A field of view of 1e-30° is still a finite (very long) lens: it renders.
    let scene = load(&camera_scene("fovy = 1e-30")).unwrap();
    assert!(trace(&scene).pixels.iter().all(|p| p.is_finite()));
}

/// A Lambertian floor at y = 0 seen from straight above, lit only by `light`.
fn light_scene(light: Light) -> Scene {
    let camera = Camera::LookAt {
        eye: Vec3::new(0.0, 5.0, 0.0),
        target: Vec3::ZERO,
        up: -Vec3::Z,
        fovy_deg: 20.0,
        near: 0.1,
        far: 20.0,
    };
    let mut scene = common::empty_scene(8, 8, camera);
    let kd = Vec3::new(0.6, 0.5, 0.4);
    scene.objects.push(common::object(
        "floor",
        common::floor(10.0, 0.0),
        common::lambert(kd, Vec3::ZERO),
    ));
    scene.lights.push(light);
    scene
}

/// The extreme lights of the issue, and where they must light the floor from.
pub fn extreme_lights() -> Vec<(&'static str, Light)> {
    let white = |position: Vec4, attenuation: Attenuation| Light {
        diffuse: Vec3::ONE,
        specular: Vec3::ZERO,
        position,
        attenuation,
        ..Light::default()
    };
    let none = Attenuation::default();
    let linear = Attenuation {
        constant: 1.0,
        linear: 1e-30,
        quadratic: 0.0,
    };
    vec![
        (
            "directional 1e-30",
            white(Vec4::new(1e-30, 1e-30, 1e-30, 0.0), none),
        ),
        (
            "point at 1e30",
            white(Vec4::new(1e30, 1e30, 1e30, 1.0), none),
        ),
        (
            "point with w = 1e-30",
            white(Vec4::new(1.0, 1.0, 1.0, 1e-30), none),
        ),
        (
            "point beyond f32",
            white(Vec4::new(1e10, 1e10, 1e10, 1e-30), none),
        ),
        (
            "linear attenuation at 1e30",
            white(Vec4::new(1e30, 1e30, 1e30, 1.0), linear),
        ),
    ]
}

/// Each extreme light lights the floor as the f64 equation says (a Lambertian surface under a
/// delta light shows exactly OpenGL's diffuse term), not black.
#[test]
fn extreme_lights_light_the_scene_as_the_f64_equation_says() {
    for (name, light) in extreme_lights() {
        let scene = light_scene(light);
        let env = LightingEnv::from_scene(&scene);
        let view = scene.camera.view().as_dmat4();
        let p = view.transform_point3(DVec3::ZERO);
        let n = view.transform_vector3(DVec3::Y);
        let want = shade_eye(&env, &scene.objects[0].material, p, n, true);
        assert!(want.x > 0.1, "{name}: the reference is lit ({want})");
        let img = trace(&scene);
        let got = img.get(4, 4).truncate().as_dvec3();
        assert!(
            ((got - want).abs() / want).max_element() < 1e-3,
            "{name}: traced {got}, f64 equation {want}"
        );
    }
}
