//! glTF metal/roughness materials against Blender: tests/data/blender-metal holds a scene made
//! and exported by Blender 5.3.1 (bpy) and Cycles' render of it with single-scattering GGX.
//! Over each metal sphere (its pixels found from the sphere's geometry, not painted), the path
//! tracer's mean must lie within 5 % of Cycles' in every channel.

use std::path::PathBuf;

use glam::{Mat4, Vec3, Vec4};
use illum::image::Image;
use illum::scene::{Scene, load_gltf};
use illum::trace::{TraceOptions, render};

const WIDTH: u32 = 128;
const HEIGHT: u32 = 96;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/blender-metal")
        .join(name)
}

fn cycles() -> Image {
    use exr::prelude::read_first_rgba_layer_from_file;
    let img = read_first_rgba_layer_from_file(
        data("cycles.exr"),
        |res, _| Image::new(res.width() as u32, res.height() as u32, Vec4::ZERO),
        |img: &mut Image, pos, (r, g, b, _a): (f32, f32, f32, f32)| {
            img.set(pos.x() as u32, pos.y() as u32, Vec4::new(r, g, b, 1.0))
        },
    )
    .expect("Cycles' EXR");
    img.layer_data.channel_data.pixels
}

/// The sphere an object's mesh approximates: its transform's origin and the largest vertex
/// distance from it.
fn sphere(scene: &Scene, name: &str) -> (Vec3, f32) {
    let o = scene
        .objects
        .iter()
        .find(|o| o.name == name)
        .unwrap_or_else(|| panic!("no object {name}"));
    let centre = o.transform.transform_point3(Vec3::ZERO);
    let r = o
        .mesh
        .positions
        .iter()
        .map(|&p| (o.transform.transform_point3(p) - centre).length())
        .fold(0.0, f32::max);
    (centre, r)
}

/// Pixels whose four corners all see the sphere (shrunk by 2 % for the tessellation): no
/// silhouette pixel, where the two renderers' pixel filters differ most.
fn mask(scene: &Scene, centre: Vec3, radius: f32) -> Vec<(u32, u32)> {
    let aspect = WIDTH as f32 / HEIGHT as f32;
    let inv: Mat4 = (scene.camera.projection(aspect) * scene.camera.view()).inverse();
    let eye = scene.camera.eye();
    let r = 0.98 * radius;
    let hits = |x: f32, y: f32| {
        let ndc = Vec4::new(
            2.0 * x / WIDTH as f32 - 1.0,
            1.0 - 2.0 * y / HEIGHT as f32,
            1.0,
            1.0,
        );
        let far = inv * ndc;
        let d = (far.truncate() / far.w - eye).normalize();
        let oc = eye - centre;
        let b = oc.dot(d);
        b * b - (oc.length_squared() - r * r) >= 0.0 && b < 0.0
    };
    let mut out = Vec::new();
    for y in 0..HEIGHT {
        for x in 0..WIDTH {
            let (fx, fy) = (x as f32, y as f32);
            if hits(fx, fy) && hits(fx + 1.0, fy) && hits(fx, fy + 1.0) && hits(fx + 1.0, fy + 1.0)
            {
                out.push((x, y));
            }
        }
    }
    out
}

fn mean(img: &Image, pixels: &[(u32, u32)]) -> Vec3 {
    let s: glam::DVec3 = pixels
        .iter()
        .map(|&(x, y)| img.get(x, y).truncate().as_dvec3())
        .sum();
    (s / pixels.len() as f64).as_vec3()
}

#[test]
fn metal_spheres_match_cycles_within_five_percent() {
    let mut scene = load_gltf(&data("metals.gltf")).expect("Blender's glTF");
    scene.settings.width = WIDTH;
    scene.settings.height = HEIGHT;
    assert!(
        scene
            .objects
            .iter()
            .all(|o| o.material.front.metal_roughness.is_some()),
        "every Blender material carries its metal/roughness definition"
    );
    let mut opts = TraceOptions::from_scene(&scene);
    opts.spp = 48;
    // Cycles ran with 32 bounces of every kind: 33 path segments.
    opts.max_depth = 33;
    let ours = render(&scene, &opts).expect("render").rendered.color;
    let theirs = cycles();
    assert_eq!((theirs.width, theirs.height), (WIDTH, HEIGHT));
    let mut report = String::new();
    let mut worst = 0.0f32;
    for name in ["gold", "silver", "copper"] {
        let (centre, radius) = sphere(&scene, name);
        let pixels = mask(&scene, centre, radius);
        assert!(pixels.len() > 400, "{name}: {} pixels", pixels.len());
        let (a, b) = (mean(&ours, &pixels), mean(&theirs, &pixels));
        let ratio = a / b;
        worst = worst.max((ratio - Vec3::ONE).abs().max_element());
        report += &format!(
            "{name}: {} px, illum {a:.4}, Cycles {b:.4}, ratio {ratio:.4}\n",
            pixels.len()
        );
    }
    let all: Vec<(u32, u32)> = (0..HEIGHT)
        .flat_map(|y| (0..WIDTH).map(move |x| (x, y)))
        .collect();
    let (a, b) = (mean(&ours, &all), mean(&theirs, &all));
    report += &format!(
        "whole image: illum {a:.4}, Cycles {b:.4}, ratio {:.4}\n",
        a / b
    );
    println!("{report}");
    assert!(worst <= 0.05, "off by {:.1} %:\n{report}", 100.0 * worst);
}
