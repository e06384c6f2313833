//! Gouraud lighting in a compute pass before the draw (`RasterOptions::compute_lighting`, the
//! PRELIT variants) renders exactly the image the vertex stage's lighting renders: the same
//! pixels, bit for bit, across the lighting features (spot cones of both kinds, attenuation,
//! local viewer, the reflected-vector specular, two-sided lighting with a different back,
//! the separate specular colour, clamped and HDR colour), several objects sharing the lit
//! buffer, and a mesh whose draw leaves vertices out. Big meshes take the compute path by
//! default and small ones do not; Phong, flat and textured objects never do.

mod common;

use std::sync::Arc;

use glam::{Mat4, Vec3, Vec4};
use illum::image::Image;
use illum::raster::RasterOptions;
use illum::scene::primitives::{plane, uv_sphere};
use illum::scene::{
    Attenuation, ColorControl, Light, Mesh, Scene, Shading, SpecularModel, Spot, SpotFalloff,
};

/// Two spheres (one seen from inside through a cut) and a floor, lit by a point light with
/// attenuation, a spot of each falloff and a directional light.
fn scene(two_sided: bool, separate: bool, local_viewer: bool, phong_specular: bool) -> Scene {
    let mut scene = common::lit_sphere(80, Shading::Gouraud);
    scene.settings.height = 60;
    scene.light_model.two_sided = two_sided;
    scene.light_model.local_viewer = local_viewer;
    if phong_specular {
        scene.light_model.specular_model = SpecularModel::Phong;
    }
    if separate {
        scene.light_model.color_control = ColorControl::SeparateSpecularColor;
    }
    let mut ball = common::object(
        uv_sphere(16, 32, 0.8),
        common::brass(),
        Mat4::from_translation(Vec3::new(-0.9, 0.0, 0.0)),
    );
    // A different back, so that a two-sided mix-up shows.
    ball.material.back.diffuse = Vec3::new(0.1, 0.6, 0.9);
    let mut open = uv_sphere(12, 24, 0.7);
    // Half the triangles: the open sphere shows its inside, and its draw uses fewer vertices
    // than the mesh has.
    open.indices.truncate(open.indices.len() / 2);
    let open = common::object(
        open,
        common::brass(),
        Mat4::from_translation(Vec3::new(1.0, 0.2, 0.0)) * Mat4::from_rotation_x(1.2),
    );
    let floor = common::object(
        plane(8, 8, 4.0),
        common::brass(),
        Mat4::from_translation(Vec3::new(0.0, -0.8, 0.0)),
    );
    scene.objects = vec![ball, open, floor];
    let spot = |position: Vec4, falloff| Light {
        position,
        diffuse: Vec3::new(0.7, 0.6, 0.5),
        specular: Vec3::splat(0.6),
        spot: Spot {
            direction: (Vec3::ZERO - position.truncate()).normalize(),
            cutoff_deg: 25.0,
            exponent: 4.0,
            falloff,
        },
        ..Light::default()
    };
    scene.lights = vec![
        Light {
            position: Vec4::new(-2.0, 2.0, 3.0, 1.0),
            ambient: Vec3::splat(0.1),
            diffuse: Vec3::splat(0.8),
            specular: Vec3::splat(0.9),
            attenuation: Attenuation {
                constant: 0.6,
                linear: 0.1,
                quadratic: 0.02,
            },
            ..Light::default()
        },
        spot(Vec4::new(0.0, 3.0, 2.0, 1.0), SpotFalloff::Exponent),
        spot(
            Vec4::new(2.0, 1.0, 3.0, 1.0),
            SpotFalloff::Smooth { inner_deg: 10.0 },
        ),
        Light {
            position: Vec4::new(0.3, 1.0, 0.5, 0.0),
            diffuse: Vec3::new(0.3, 0.3, 0.6),
            specular: Vec3::splat(0.3),
            ..Light::default()
        },
    ];
    scene
}

/// The image and how many objects the compute pass lit.
fn render(scene: &Scene, opts: &RasterOptions) -> Option<(Image, usize)> {
    let mut r = common::renderer(opts)?;
    let gpu = r.upload(scene).expect("upload");
    let lit = gpu.compute_lit_objects();
    Some((r.render(&gpu).expect("render").rendered.color, lit))
}

fn differing(a: &Image, b: &Image) -> usize {
    a.pixels
        .iter()
        .zip(&b.pixels)
        .filter(|(a, b)| a.to_array().map(f32::to_bits) != b.to_array().map(f32::to_bits))
        .count()
}

#[test]
fn compute_lighting_renders_the_vertex_stage_image_bit_for_bit() {
    let configs = [
        (false, false, false, false),
        (true, false, false, false),
        (false, true, true, false),
        (true, true, false, true),
    ];
    for (two_sided, separate, local_viewer, phong_specular) in configs {
        for clamp in [true, false] {
            let scene = scene(two_sided, separate, local_viewer, phong_specular);
            let name = format!(
                "two-sided {two_sided}, separate {separate}, local viewer {local_viewer}, \
                 phong specular {phong_specular}, clamp {clamp}"
            );
            let opts = |compute| RasterOptions {
                clamp,
                compute_lighting: Some(compute),
                ..common::options()
            };
            let Some((vertex_stage, none)) = render(&scene, &opts(false)) else {
                return;
            };
            let (compute, lit) = render(&scene, &opts(true)).expect("a renderer");
            assert_eq!(none, 0, "{name}: the vertex stage lit everything");
            assert_eq!(lit, 3, "{name}: the compute pass lit every object");
            let background = scene.settings.background;
            let covered = vertex_stage
                .pixels
                .iter()
                .filter(|p| **p != background)
                .count();
            assert!(covered > 1000, "{name}: the scene is drawn ({covered} px)");
            assert_eq!(differing(&compute, &vertex_stage), 0, "{name}");
        }
    }
}

/// A UV sphere of about `vertices` vertices.
fn sphere_of(vertices: usize) -> Mesh {
    let n = (vertices as f64 / 2.0).sqrt().ceil() as u32;
    uv_sphere(n, 2 * n, 1.0)
}

#[test]
fn big_gouraud_meshes_take_the_compute_path_by_default() {
    let mut scene = common::lit_sphere(48, Shading::Gouraud);
    let small = sphere_of(2_000);
    let big = sphere_of(30_000);
    assert!(big.positions.len() >= 20_000 && small.positions.len() < 20_000);
    let mut far = scene.objects[0].clone();
    far.transform = Mat4::from_translation(Vec3::new(0.0, 0.0, -3.0));
    far.mesh = Arc::new(small);
    scene.objects[0].mesh = Arc::new(big);
    scene.objects.push(far);
    let opts = common::options();
    let Some(mut r) = common::renderer(&opts) else {
        return;
    };
    let gpu = r.upload(&scene).expect("upload");
    assert_eq!(gpu.compute_lit_objects(), 1);
    let names = gpu.variant_names();
    assert!(names[0].contains("+prelit"), "{names:?}");
    assert!(!names[1].contains("+prelit"), "{names:?}");
    // The same image as the vertex stage's.
    let image = r.render(&gpu).expect("render").rendered.color;
    let vertex_stage = RasterOptions {
        compute_lighting: Some(false),
        ..opts
    };
    let (expected, _) = render(&scene, &vertex_stage).expect("a renderer");
    assert_eq!(differing(&image, &expected), 0);
}

#[test]
fn only_plain_gouraud_objects_are_lit_by_the_compute_pass() {
    let opts = RasterOptions {
        compute_lighting: Some(true),
        ..common::options()
    };
    for shading in [Shading::Phong, Shading::Flat] {
        let scene = scene(true, true, false, false);
        let mut scene = scene;
        scene.settings.shading = shading;
        let Some((_, lit)) = render(&scene, &opts) else {
            return;
        };
        assert_eq!(lit, 0, "{shading:?}");
    }
    // Per-object shading: the Gouraud object alone.
    let mut scene = scene(false, false, false, false);
    scene.objects[1].shading = Some(Shading::Phong);
    scene.objects[2].shading = Some(Shading::Flat);
    let (_, lit) = render(&scene, &opts).expect("a renderer");
    assert_eq!(lit, 1);
}

/// The guards of the light loop (far lights sent scaled, the safe normalisation, the
/// attenuation floor) give the same bits in the compute pass: lights at 1e30, beyond f32
/// after the division by w, a directional light of length 1e-30, attenuation at 1e30, HDR.
#[test]
fn extreme_lights_give_the_same_bits_in_the_compute_pass() {
    let mut scene = scene(true, true, true, false);
    let light = |position: Vec4, linear: f32| Light {
        position,
        diffuse: Vec3::new(0.6, 0.5, 0.4),
        specular: Vec3::splat(0.5),
        attenuation: Attenuation {
            constant: 1.0,
            linear,
            quadratic: 0.0,
        },
        ..Light::default()
    };
    scene.lights = vec![
        light(Vec4::new(1e30, 1e30, 1e30, 1.0), 0.0),
        light(Vec4::new(1e10, 1e10, 1e10, 1e-30), 0.0),
        light(Vec4::new(1e-30, 1e-30, 1e-30, 0.0), 0.0),
        light(Vec4::new(-1e30, 1e30, 1e30, 1.0), 1e-30),
    ];
    let opts = |compute| RasterOptions {
        clamp: false,
        compute_lighting: Some(compute),
        ..common::options()
    };
    let Some((vertex_stage, _)) = render(&scene, &opts(false)) else {
        return;
    };
    let (compute, lit) = render(&scene, &opts(true)).expect("a renderer");
    assert_eq!(lit, 3);
    assert_eq!(differing(&compute, &vertex_stage), 0);
}
