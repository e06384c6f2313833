//! Vertex colours in the path tracer against analytic answers: a colour gradient read through
//! `GL_COLOR_MATERIAL` as diffuse under a directional light, and as emission seen directly,
//! equals the interpolated colour at every pixel; a uniformly coloured emitter lights a floor as
//! the same constant emission does; lighting off shows the colours.

#[path = "trace_support/mod.rs"]
mod common;

use common::*;
use glam::{DVec3, DVec4, Vec3, Vec4};
use illum::scene::{
    Camera, ColorMaterial, ColorMaterialFace, ColorMaterialMode, Light, Mesh, Scene,
};
use illum::trace::{TraceOptions, render};

/// The colour at world x: linear, so interpolation over any triangulation is exact.
fn gradient(x: f64) -> DVec3 {
    DVec3::new(0.45 + 0.1 * x, 0.5, 0.5 - 0.08 * x)
}

/// A 4×4 quad at z = `z` facing +z, with the gradient (or `uniform`) as its vertex colours.
fn quad(z: f32, uniform: Option<Vec4>) -> Mesh {
    let p = [(-2.0, -2.0), (2.0, -2.0), (2.0, 2.0), (-2.0, 2.0)];
    Mesh {
        positions: p.iter().map(|&(x, y)| Vec3::new(x, y, z)).collect(),
        normals: vec![Vec3::Z; 4],
        uvs: None,
        colors: Some(
            p.iter()
                .map(|&(x, _)| uniform.unwrap_or(gradient(x as f64).as_vec3().extend(1.0)))
                .collect(),
        ),
        indices: vec![[0, 1, 2], [0, 2, 3]],
    }
}

fn camera() -> Camera {
    Camera::LookAt {
        eye: Vec3::new(0.0, 0.0, 2.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fovy_deg: 40.0,
        near: 0.1,
        far: 10.0,
    }
}

fn gradient_scene(mode: ColorMaterialMode) -> Scene {
    let mut s = empty_scene(24, 24, camera());
    // A material the colour must replace: black diffuse, and emission only where asked.
    s.objects.push(object(
        "quad",
        quad(0.0, None),
        lambert(Vec3::new(0.9, 0.1, 0.0), Vec3::ZERO),
    ));
    s.settings.color_material = Some(ColorMaterial {
        face: ColorMaterialFace::FrontAndBack,
        mode,
    });
    s
}

/// The gradient at each pixel centre's point on the plane z = 0: a box-filtered linear
/// function's mean over a pixel is its value at the centre (the plane is parallel to the image,
/// so the pixel maps to it affinely).
fn expected(s: &Scene) -> Vec<DVec3> {
    let (w, h) = (s.settings.width, s.settings.height);
    let inv = (s.camera.projection(s.settings.aspect()).as_dmat4() * s.camera.view().as_dmat4())
        .inverse();
    let mut out = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let nx = 2.0 * (x as f64 + 0.5) / w as f64 - 1.0;
            let ny = 1.0 - 2.0 * (y as f64 + 0.5) / h as f64;
            let a = inv * DVec4::new(nx, ny, -1.0, 1.0);
            let b = inv * DVec4::new(nx, ny, 0.0, 1.0);
            let (a, b) = (a.truncate() / a.w, b.truncate() / b.w);
            let p = a + (-a.z / (b.z - a.z)) * (b - a);
            out.push(gradient(p.x));
        }
    }
    out
}

fn run(s: &Scene, spp: u32, max_depth: u32) -> illum::image::Image {
    let mut opts = TraceOptions::from_scene(s);
    opts.spp = spp;
    opts.max_depth = max_depth;
    render(s, &opts).expect("render").rendered.color
}

fn assert_matches_gradient(s: &Scene, img: &illum::image::Image) {
    let want = expected(s);
    let mut mean = DVec3::ZERO;
    let mut want_mean = DVec3::ZERO;
    for (i, (p, e)) in img.pixels.iter().zip(&want).enumerate() {
        let got = p.truncate().as_dvec3();
        assert!(
            (got - *e).abs().max_element() < 3e-3,
            "pixel {i}: {got} vs {e}"
        );
        mean += got;
        want_mean += *e;
    }
    let n = want.len() as f64;
    assert!(
        (mean / n - want_mean / n).abs().max_element() < 3e-4,
        "{} vs {}",
        mean / n,
        want_mean / n
    );
}

#[test]
fn diffuse_colour_gradient_under_a_directional_light_is_the_colour() {
    for mode in [
        ColorMaterialMode::Diffuse,
        ColorMaterialMode::AmbientAndDiffuse,
    ] {
        let mut s = gradient_scene(mode);
        // Straight on with colour 1: radiance K_d · 1 · cos 0 = K_d (docs/conventions.md).
        s.lights.push(Light {
            diffuse: Vec3::ONE,
            position: Vec4::new(0.0, 0.0, 1.0, 0.0),
            ..Light::default()
        });
        let img = run(&s, 16, 2);
        assert_matches_gradient(&s, &img);
    }
}

#[test]
fn emission_colour_gradient_seen_directly_is_the_colour() {
    let s = gradient_scene(ColorMaterialMode::Emission);
    let img = run(&s, 16, 1);
    assert_matches_gradient(&s, &img);
    // Without colour material the quad is its material: black, not emitting.
    let mut off = s.clone();
    off.settings.color_material = None;
    assert!(
        run(&off, 4, 1)
            .pixels
            .iter()
            .all(|p| p.truncate() == Vec3::ZERO)
    );
}

#[test]
fn lighting_off_shows_the_vertex_colours() {
    let mut s = gradient_scene(ColorMaterialMode::Specular);
    s.light_model.lighting = false;
    let img = run(&s, 16, 8);
    assert_matches_gradient(&s, &img);
}

/// A uniformly coloured emitter (colour material's emission, the material's own emission zero)
/// lights a floor as the same constant emission does: next-event estimation samples it by its
/// colour's power and radiates the colour. A uniformly coloured diffuse floor renders as the
/// same constant diffuse colour. Equal within noise (the image means, 64 samples a pixel).
#[test]
fn uniform_colours_render_as_the_constant_material() {
    let cam = Camera::LookAt {
        eye: Vec3::new(0.0, 1.5, 3.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fovy_deg: 50.0,
        near: 0.1,
        far: 20.0,
    };
    let emit = Vec4::new(2.0, 1.5, 1.0, 1.0);
    let kd = Vec4::new(0.6, 0.4, 0.2, 1.0);
    // `light_color` / `floor_color`: that object's constant term comes from uniform vertex
    // colours (its material's term set to something else) under colour material `mode`.
    let scene = |light_color: bool, floor_color: bool, mode: ColorMaterialMode| {
        let mut s = empty_scene(24, 24, cam.clone());
        let mut light = quad(0.0, Some(emit));
        // A 1×1 quad one unit up, facing down.
        for p in &mut light.positions {
            *p = Vec3::new(p.x * 0.25, 1.0, p.y * 0.25);
        }
        // (x, y) → (x, 1, y) turns the +z winding to face -y.
        light.normals = vec![-Vec3::Y; 4];
        if !light_color {
            light.colors = None;
        }
        let e = if light_color {
            Vec3::ZERO
        } else {
            emit.truncate()
        };
        s.objects
            .push(object("light", light, lambert(Vec3::ZERO, e)));
        let mut ground = floor(6.0, 0.0);
        ground.colors = floor_color.then(|| vec![kd; ground.positions.len()]);
        let d = if floor_color {
            Vec3::splat(0.9)
        } else {
            kd.truncate()
        };
        s.objects
            .push(object("floor", ground, lambert(d, Vec3::ZERO)));
        s.settings.color_material = Some(ColorMaterial {
            face: ColorMaterialFace::FrontAndBack,
            mode,
        });
        s
    };
    let reference = mean_rgb(&run(
        &scene(false, false, ColorMaterialMode::Emission),
        64,
        3,
    ));
    for (name, s) in [
        (
            "coloured emitter",
            scene(true, false, ColorMaterialMode::Emission),
        ),
        (
            "coloured floor",
            scene(false, true, ColorMaterialMode::Diffuse),
        ),
    ] {
        let m = mean_rgb(&run(&s, 64, 3));
        assert!(
            ((m - reference) / reference).abs().max_element() < 0.02,
            "{name}: {m} vs constant {reference}"
        );
    }
}
