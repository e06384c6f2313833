//! Lights that cannot reach an object are left out of its draw
//! (`RasterOptions::cull_lights`, on by default) without changing a pixel: spotlights whose
//! cone misses an object (OpenGL's exponent cone, glTF's smooth one, a directional light's
//! cone) render the same as with every light evaluated everywhere, in every shading mode and
//! under MSAA, and the objects they miss really are drawn with fewer lights.

mod common;

use glam::{Mat4, Vec3, Vec4};
use illum::image::Image;
use illum::raster::RasterOptions;
use illum::scene::primitives::{plane, uv_sphere};
use illum::scene::{Camera, FlatSource, Light, Scene, Shading, Spot, SpotFalloff};

fn spot(position: Vec4, direction: Vec3, cutoff_deg: f32, falloff: SpotFalloff) -> Light {
    Light {
        position,
        ambient: Vec3::splat(0.05),
        diffuse: Vec3::new(0.6, 0.5, 0.4),
        specular: Vec3::splat(0.5),
        spot: Spot {
            direction,
            cutoff_deg,
            exponent: if falloff == SpotFalloff::Exponent {
                8.0
            } else {
                0.0
            },
            falloff,
        },
        ..Light::default()
    }
}

/// Two spheres on a floor and a small one aside: a white point light, a narrow spot on each
/// of the two (each misses the other sphere and the small one), and three spots that miss
/// everything (one up into the sky, a smooth one
/// away from the scene, a directional one whose cone faces away from its own direction).
fn scene(shading: Shading) -> Scene {
    let mut scene = common::lit_sphere(96, shading);
    scene.settings.height = 72;
    scene.settings.flat_source = FlatSource::FaceNormal;
    scene.camera = Camera::LookAt {
        eye: Vec3::new(0.0, 2.5, 7.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fovy_deg: 40.0,
        near: 1.0,
        far: 30.0,
    };
    let ball = |x: f32| {
        common::object(
            uv_sphere(24, 48, 0.7),
            common::brass(),
            Mat4::from_translation(Vec3::new(x, 0.0, 0.0)),
        )
    };
    let floor = common::object(
        plane(32, 32, 6.0),
        common::brass(),
        Mat4::from_translation(Vec3::new(0.0, -0.7, 0.0)),
    );
    let mut aside = ball(3.0);
    aside.transform =
        Mat4::from_translation(Vec3::new(3.0, 1.2, -1.0)) * Mat4::from_scale(Vec3::splat(0.5));
    scene.objects = vec![ball(-1.5), ball(1.5), floor, aside];
    let down = Vec3::NEG_Y;
    let smooth = SpotFalloff::Smooth { inner_deg: 20.0 };
    scene.lights = vec![
        Light {
            position: Vec4::new(0.0, 4.0, 4.0, 1.0),
            diffuse: Vec3::splat(0.4),
            specular: Vec3::splat(0.4),
            ..Light::default()
        },
        spot(
            Vec4::new(-1.5, 3.0, 0.0, 1.0),
            down,
            15.0,
            SpotFalloff::Exponent,
        ),
        spot(Vec4::new(1.5, 3.0, 0.0, 1.0), down, 15.0, smooth),
        spot(
            Vec4::new(0.0, 5.0, 0.0, 1.0),
            Vec3::Y,
            30.0,
            SpotFalloff::Exponent,
        ),
        spot(Vec4::new(-1.5, 0.0, 5.0, 1.0), Vec3::Z, 40.0, smooth),
        spot(
            Vec4::new(0.0, 1.0, 0.0, 0.0),
            Vec3::Y,
            45.0,
            SpotFalloff::Exponent,
        ),
    ];
    scene
}

/// The image and the lights each object was drawn with, lights culled or not.
fn render(scene: &Scene, msaa: u32, cull_lights: bool) -> Option<(Image, Vec<u32>)> {
    let opts = RasterOptions {
        msaa,
        cull_lights,
        ..common::options()
    };
    let mut r = common::renderer(&opts)?;
    let gpu = r.upload(scene).expect("upload");
    let counts = gpu.lights_per_object();
    Some((r.render(&gpu).expect("render").rendered.color, counts))
}

fn differing(a: &Image, b: &Image) -> usize {
    a.pixels
        .iter()
        .zip(&b.pixels)
        .filter(|(a, b)| a != b)
        .count()
}

#[test]
fn lights_that_cannot_reach_are_skipped_and_the_image_is_unchanged() {
    for (shading, msaa) in [
        (Shading::Gouraud, 1),
        (Shading::Phong, 1),
        (Shading::Flat, 1),
        (Shading::Phong, 4),
    ] {
        // Every light, then the spots alone (the small sphere is then lit by none).
        for point_light in [true, false] {
            let mut scene = scene(shading);
            if !point_light {
                scene.lights.remove(0);
            }
            let n = scene.lights.len() as u32;
            let name = format!("{shading:?}, msaa {msaa}, {n} lights");
            let Some((culled, counts)) = render(&scene, msaa, true) else {
                return;
            };
            let (every, all_counts) = render(&scene, msaa, false).expect("a renderer");
            assert_eq!(all_counts, [n; 4], "{name}");
            // Under MSAA a pixel's position may lie off its triangle: only the directional
            // light's cone (the same for every point) is judged there.
            let p = point_light as u32;
            let expected = if msaa == 1 {
                [1 + p, 1 + p, 2 + p, p]
            } else {
                [n - 1; 4]
            };
            assert_eq!(counts, expected, "{name}: lights per object");
            let changed = differing(&culled, &every);
            if changed > 0 {
                common::save_png(&culled, "light_reach_culled");
                common::save_png(&every, "light_reach_every");
            }
            assert_eq!(
                changed, 0,
                "{name}: pixels that change when lights are culled"
            );
            // The spots do light the scene: without them it is another image.
            let mut point_only = scene.clone();
            point_only.lights.truncate(p as usize);
            let (plain, _) = render(&point_only, msaa, true).expect("a renderer");
            assert_ne!(
                plain.pixels, culled.pixels,
                "{name}: the spots light nothing"
            );
        }
    }
}

/// An object no light reaches is drawn without the per-light code (lavapipe would run the
/// loop's body once, masked, for no light at all).
#[test]
fn an_object_no_light_reaches_gets_the_variant_without_light_code() {
    let mut scene = scene(Shading::Phong);
    scene.lights.remove(0);
    let opts = RasterOptions {
        validation: false,
        ..RasterOptions::default()
    };
    let Some(mut r) = common::renderer(&opts) else {
        return;
    };
    let names = r.upload(&scene).expect("upload").variant_names();
    assert!(
        names[0].contains("spot") && names[0].contains("specular"),
        "{names:?}"
    );
    assert!(
        !names[3].contains("spot") && !names[3].contains("specular"),
        "{names:?}"
    );
}
