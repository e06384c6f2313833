//! The local renderer's two spot models and directional cones agree per pixel with the f64
//! equation of `illum::shading` (read back as AOVs, as in tests/raster_aov.rs): glTF's smooth
//! falloff (an extension beyond OpenGL 2.1) on point lights and on a directional light, and
//! OpenGL's cone on a directional light (`w = 0`), which OpenGL 2.1 applies to its direction.

mod common;

use common::aov::{aov_options, compare};
use glam::{Mat4, Vec3, Vec4};
use illum::scene::{Attenuation, Light, Scene, Shading, Spot, SpotFalloff};

const TOLERANCE: f64 = 1e-4;
const FLOOR: f64 = 1e-2;

/// The lit sphere in front of a wall, so that cones show on a flat surface too.
fn stage() -> Scene {
    let mut scene = common::lit_sphere(96, Shading::Phong);
    scene.lights.clear();
    let wall = common::uv_sphere(8, 16, 1.0);
    // A flattened sphere behind the unit sphere: a wall with smoothly varying normals.
    scene.objects.push(common::object(
        wall,
        illum::scene::Material::default(),
        Mat4::from_translation(Vec3::new(0.0, 0.0, -2.0))
            * Mat4::from_scale(Vec3::new(3.0, 3.0, 0.2)),
    ));
    scene
}

fn gltf_spot(position: Vec4, direction: Vec3, inner: f32, outer: f32) -> Light {
    Light {
        position,
        diffuse: Vec3::new(0.9, 0.8, 0.6),
        specular: Vec3::splat(0.7),
        ambient: Vec3::splat(0.05),
        attenuation: Attenuation {
            constant: 0.2,
            linear: 0.0,
            quadratic: 0.05,
        },
        spot: Spot {
            direction,
            cutoff_deg: outer,
            exponent: 0.0,
            falloff: SpotFalloff::Smooth { inner_deg: inner },
        },
        ..Light::default()
    }
}

fn assert_agrees(scene: &Scene) -> Option<f64> {
    let mut r = common::renderer(&aov_options())?;
    let gpu = r.upload(scene).expect("upload");
    // Objects a spotlight reaches evaluate its cone; one no light reaches (a directional
    // light outside its own cone) is drawn without light code at all.
    for (variant, lights) in gpu.variant_names().iter().zip(gpu.lights_per_object()) {
        assert_eq!(
            variant.contains("+spot"),
            lights > 0,
            "{variant}, {lights} lights"
        );
    }
    let a = compare(&mut r, scene, FLOOR);
    eprintln!("{}: {a:?}", scene.name);
    assert!(a.covered > 1000, "only {} pixels covered", a.covered);
    assert!(
        a.skipped * 100 < a.covered,
        "skipped {} of {}",
        a.skipped,
        a.covered
    );
    assert_eq!(a.non_finite, 0);
    assert!(a.worst_relative <= TOLERANCE, "{a:?}");
    Some(a.worst_relative)
}

/// Mean colour of the rendered image, to see that a light is not black everywhere.
fn mean(scene: &Scene) -> Option<Vec3> {
    let mut r = common::renderer(&aov_options())?;
    let gpu = r.upload(scene).expect("upload");
    let img = r.render(&gpu).expect("render").rendered.color;
    let sum: Vec4 = img.pixels.iter().copied().sum();
    Some((sum / img.pixels.len() as f32).truncate())
}

#[test]
fn gltf_smooth_spots_match_the_f64_equation() {
    let mut scene = stage();
    scene.name = "gltf spots".into();
    // Cones whose falloff crosses both the sphere and the wall.
    scene.lights.push(gltf_spot(
        Vec4::new(-1.0, 2.0, 4.0, 1.0),
        Vec3::new(0.3, -0.5, -1.0),
        8.0,
        25.0,
    ));
    scene.lights.push(gltf_spot(
        Vec4::new(2.5, -1.0, 3.0, 1.0),
        Vec3::new(-0.6, 0.3, -1.0),
        0.0,
        30.0,
    ));
    assert_agrees(&scene);
}

#[test]
fn directional_lights_keep_their_cone() {
    let mut scene = stage();
    scene.name = "directional cones".into();
    let from = Vec3::new(0.3, 0.4, 1.0).normalize();
    let light = |cutoff_deg: f32, falloff: SpotFalloff, exponent: f32| Light {
        position: from.extend(0.0),
        diffuse: Vec3::new(0.8, 0.7, 0.5),
        specular: Vec3::splat(0.5),
        spot: Spot {
            // 15° away from the light's own direction of travel (-from).
            direction: (Mat4::from_rotation_y(15f32.to_radians()).transform_vector3(-from)),
            cutoff_deg,
            exponent,
            falloff,
        },
        ..Light::default()
    };
    // Inside OpenGL's 30° cone: cos^3 15° = 0.901 of the light.
    scene.lights = vec![light(30.0, SpotFalloff::Exponent, 3.0)];
    assert_agrees(&scene);
    let lit = mean(&scene);
    // Outside a 10° cone the light is black, as in OpenGL and Mesa, so it reaches nothing.
    scene.lights = vec![light(10.0, SpotFalloff::Exponent, 0.0)];
    assert_agrees(&scene);
    if let Some(mut r) = common::renderer(&aov_options()) {
        let gpu = r.upload(&scene).expect("upload");
        assert!(gpu.lights_per_object().iter().all(|&n| n == 0));
    }
    let dark = mean(&scene);
    scene.lights.clear();
    if let (Some(lit), Some(dark), Some(none)) = (lit, dark, mean(&scene)) {
        assert!((dark - none).abs().max_element() < 1e-6, "{dark} vs {none}");
        assert!((lit - none).min_element() > 0.05, "{lit} vs {none}");
    }
    // glTF's falloff on a directional light: 15° between 10° and 20° gives t² of about 0.25.
    scene.lights = vec![light(20.0, SpotFalloff::Smooth { inner_deg: 10.0 }, 0.0)];
    assert_agrees(&scene);
}
