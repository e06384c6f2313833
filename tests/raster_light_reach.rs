//! Lights that cannot reach an object are left out of its draw
//! (`RasterOptions::cull_lights`, on by default) without changing a pixel: spotlights whose
//! cone misses an object (OpenGL's exponent cone, glTF's smooth one, a directional light's
//! cone) render the same as with every light evaluated everywhere, in every shading mode and
//! under MSAA, and the objects they miss really are drawn with fewer lights. A Phong object's
//! clusters of triangles are drawn with the lights that reach some pixel of them (spots
//! missing the cluster, lights without ambient behind every face of it), the image again
//! unchanged to the bit.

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

/// A Phong sphere with lights that reach it but not every part of it: point lights on all
/// sides and directional ones from behind, without ambient (each is behind the faces of
/// some clusters), narrow spots that light a patch, and one light with ambient behind.
fn clustered_scene(two_sided: bool) -> Scene {
    let mut scene = common::lit_sphere(80, Shading::Phong);
    scene.objects[0].mesh = std::sync::Arc::new(uv_sphere(48, 96, 1.0));
    scene.light_model.two_sided = two_sided;
    let point = |x: f32, y: f32, z: f32, w: f32| Light {
        position: Vec4::new(x, y, z, w),
        diffuse: Vec3::new(0.3, 0.25, 0.2),
        specular: Vec3::splat(0.3),
        ..Light::default()
    };
    scene.lights = vec![
        point(-3.0, 3.0, 5.0, 1.0),
        point(3.0, -2.0, -4.0, 1.0),
        point(0.0, 4.0, -1.0, 1.0),
        point(-1.0, 0.2, -1.0, 0.0),
        point(1.0, -0.5, 0.3, 0.0),
        Light {
            ambient: Vec3::splat(0.05),
            ..point(0.0, 0.0, -6.0, 1.0)
        },
        spot(
            Vec4::new(0.0, 0.0, 4.0, 1.0),
            Vec3::NEG_Z,
            6.0,
            SpotFalloff::Exponent,
        ),
        spot(
            Vec4::new(2.0, 2.0, 3.0, 1.0),
            Vec3::new(-2.0, -2.0, -3.0).normalize(),
            4.0,
            SpotFalloff::Smooth { inner_deg: 2.0 },
        ),
    ];
    scene
}

/// A Phong object's clusters of triangles are drawn with the lights that reach some pixel of
/// them, and the image does not change by a bit; with two-sided lighting only the spots'
/// cones leave lights out, and under MSAA the object is drawn whole with all its lights.
#[test]
fn phong_clusters_are_drawn_with_their_own_lights_and_the_image_is_unchanged() {
    for (two_sided, msaa) in [(false, 1), (true, 1), (false, 4)] {
        let name = format!("two-sided {two_sided}, msaa {msaa}");
        let scene = clustered_scene(two_sided);
        let n = scene.lights.len() as u32;
        // The clusters' draws alone, none left out as culled (tests/raster_culled_clusters.rs).
        let opts = |cull_lights| RasterOptions {
            msaa,
            cull_lights,
            cull_clusters: false,
            ..common::options()
        };
        let Some(mut r) = common::renderer(&opts(true)) else {
            return;
        };
        let gpu = r.upload(&scene).expect("upload");
        let draws = gpu.light_draws().remove(0);
        let culled = r.render(&gpu).expect("render").rendered.color;
        let mut every_r = common::renderer(&opts(false)).expect("a renderer");
        let every_gpu = every_r.upload(&scene).expect("upload");
        assert_eq!(every_gpu.light_draws()[0].len(), 1, "{name}");
        let every = every_r.render(&every_gpu).expect("render").rendered.color;
        let changed = differing(&culled, &every);
        if changed > 0 {
            common::save_png(&culled, "light_reach_clusters_culled");
            common::save_png(&every, "light_reach_clusters_every");
        }
        assert_eq!(changed, 0, "{name}: pixels that change with cluster lights");

        // The draws cover the object's indices in order.
        let mut next = 0;
        for d in &draws {
            assert_eq!(d.first_index, next, "{name}: {draws:?}");
            next += d.index_count;
        }
        assert_eq!(
            next,
            scene.objects[0].mesh.indices.len() as u32 * 3,
            "{name}"
        );
        let fewest = draws.iter().map(|d| d.light_count).min().expect("a draw");
        let most = draws.iter().map(|d| d.light_count).max().expect("a draw");
        if msaa > 1 {
            assert_eq!(draws.len(), 1, "{name}");
            assert_eq!(most, n, "{name}");
        } else if two_sided {
            // The spots' patches keep them; elsewhere both are left out.
            assert!(draws.len() > 1, "{name}: {draws:?}");
            assert_eq!((fewest, most), (n - 2, n), "{name}: {draws:?}");
        } else {
            // The light with ambient lights every cluster; the others not all of them, and
            // on average a triangle is drawn with at most 7 of the 8.
            assert!(draws.len() > 2, "{name}: {draws:?}");
            assert!(fewest <= n - 4 && most <= n, "{name}: {draws:?}");
            let lit: u32 = draws.iter().map(|d| d.index_count * d.light_count).sum();
            assert!(lit <= next * (n - 1), "{name}: {draws:?}");
        }
    }
}
