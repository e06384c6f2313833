//! Per-pixel (Phong) shading on the GPU agrees with the f64 equation of `illum::shading`,
//! evaluated at each pixel's own eye-space position and normal (read back as AOVs), to 1e-4
//! relative in HDR.

mod common;

use common::aov::{aov_options, compare};
use common::gl_reference;
use glam::{Vec3, Vec4};
use illum::scene::{Attenuation, Light, LightSpace, Shading, SpecularModel, Spot};

/// Relative tolerance of the issue; colours below FLOOR are compared absolutely to 1e-4·FLOOR.
const TOLERANCE: f64 = 1e-4;
const FLOOR: f64 = 1e-2;

fn assert_agrees(scene: &illum::scene::Scene) {
    let Some(mut r) = common::renderer(&aov_options()) else {
        return;
    };
    let a = compare(&mut r, scene, FLOOR);
    eprintln!("{}: {a:?}", scene.name);
    assert!(
        a.covered > 100,
        "{}: only {} pixels covered",
        scene.name,
        a.covered
    );
    assert!(
        a.skipped * 100 < a.covered,
        "{}: skipped {} of {}",
        scene.name,
        a.skipped,
        a.covered
    );
    assert_eq!(a.non_finite, 0);
    assert!(a.worst_relative <= TOLERANCE, "{}: {a:?}", scene.name);
}

#[test]
fn gl_reference_scenes_per_pixel() {
    for name in gl_reference::SCENES {
        assert_agrees(&gl_reference::load(name));
    }
}

#[test]
fn local_viewer_and_phong_specular() {
    let mut scene = common::lit_sphere(96, Shading::Phong);
    scene.light_model.local_viewer = true;
    assert_agrees(&scene);
    scene.light_model.specular_model = SpecularModel::Phong;
    assert_agrees(&scene);
    scene.light_model.local_viewer = false;
    assert_agrees(&scene);
}

#[test]
fn many_lights_attenuation_spots_emission_and_eye_lights() {
    let mut scene = common::lit_sphere(96, Shading::Phong);
    scene.objects[0].material.front.emission = Vec3::new(0.05, 0.0, 0.02);
    scene.lights.push(Light {
        position: Vec4::new(0.0, 0.0, 3.0, 1.0),
        space: LightSpace::Eye,
        ambient: Vec3::splat(0.1),
        diffuse: Vec3::new(0.2, 0.4, 0.9),
        specular: Vec3::splat(0.5),
        attenuation: Attenuation {
            constant: 0.5,
            linear: 0.3,
            quadratic: 0.1,
        },
        spot: Spot {
            direction: Vec3::new(0.0, 0.0, -1.0),
            cutoff_deg: 25.0,
            exponent: 4.0,
            ..Spot::default()
        },
        ..Light::default()
    });
    scene.lights.push(Light {
        position: Vec4::new(1.0, -1.0, 0.5, 0.0),
        diffuse: Vec3::new(0.5, 0.2, 0.1),
        specular: Vec3::splat(0.3),
        ..Light::default()
    });
    for k in 0..8 {
        let a = k as f32 * 0.8;
        scene.lights.push(Light {
            position: Vec4::new(3.0 * a.cos(), 3.0 * a.sin(), 2.0, 1.0),
            diffuse: Vec3::splat(0.05),
            specular: Vec3::splat(0.05),
            attenuation: Attenuation {
                constant: 1.0,
                linear: 0.1,
                quadratic: 0.0,
            },
            ..Light::default()
        });
    }
    scene.lights.push(Light {
        enabled: false,
        diffuse: Vec3::splat(100.0),
        ..Light::default()
    });
    assert_agrees(&scene);
}

/// Phong reads a draw's lights from a uniform window of 170 rows when they fit and from the
/// storage buffer when they do not; both agree with the f64 equation (170 and 171 dim point
/// lights in a small cloud in front of the sphere, each lighting most of what the camera
/// sees, their terminators near its outline).
#[test]
fn lights_beyond_the_uniform_window_come_from_the_storage_buffer() {
    for (count, uniform) in [(170, true), (171, false)] {
        let mut scene = common::lit_sphere(64, Shading::Phong);
        scene.name = format!("{count} lights");
        scene.lights = (0..count)
            .map(|i| {
                let a = i as f32 * 2.399_963;
                let y = 1.0 - 2.0 * (i as f32 + 0.5) / count as f32;
                let r = (1.0 - y * y).sqrt();
                Light {
                    position: Vec3::new(0.5 * r * a.cos(), 0.5 * y, 4.0 + r * a.sin()).extend(1.0),
                    diffuse: Vec3::splat(2.0 / count as f32),
                    specular: Vec3::splat(1.0 / count as f32),
                    ..Light::default()
                }
            })
            .collect();
        let Some(mut r) = common::renderer(&aov_options()) else {
            return;
        };
        let names = r.upload(&scene).expect("upload").variant_names();
        assert_eq!(names[0].contains("+uniform_lights"), uniform, "{names:?}");
        assert_agrees(&scene);
    }
}
