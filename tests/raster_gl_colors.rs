//! Vertex colours through `GL_COLOR_MATERIAL` against Mesa's real fixed-function OpenGL
//! (tests/data/gl-colors/, made by its make_references.py with OSMesa + PyOpenGL): each
//! `glColorMaterial` mode, the front, back and both faces with two-sided lighting (`GL_BACK`
//! in every mode), Gouraud and flat shading, the colours read from OBJ's `v x y z r g b`. Each
//! must have at least 99 % of pixels within 2/255 and none off by more than 4/255, in an 8-bit
//! target as GL's, and must not match with colour material turned off.

mod common;

use std::path::PathBuf;

use glam::Vec4;
use illum::image::Image;
use illum::raster::{ColorFormat, RasterOptions};
use illum::scene::Scene;

fn folder(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/gl-colors")
        .join(name)
}

fn reference(name: &str) -> Image {
    let img = image::open(folder(name).join("render.png")).expect("reference PNG");
    let rgb = img.to_rgb32f();
    let mut out = Image::new(rgb.width(), rgb.height(), Vec4::ONE);
    for (x, y, p) in rgb.enumerate_pixels() {
        out.set(x, y, Vec4::new(p[0], p[1], p[2], 1.0));
    }
    out
}

fn load(name: &str) -> Scene {
    illum::scene::load_scene(folder(name).join("scene.toml")).expect("scene")
}

/// `scene` in an 8-bit target, as GL's, and its objects' shader variants; `None` without a
/// Vulkan device.
fn render(scene: &Scene) -> Option<(Image, Vec<String>)> {
    let opts = RasterOptions {
        color_format: ColorFormat::Rgba8,
        ..common::options()
    };
    let mut r = common::renderer(&opts)?;
    let gpu = r.upload(scene).expect("upload");
    Some((
        r.render(&gpu).expect("render").rendered.color,
        gpu.variant_names(),
    ))
}

/// Renders `scene` and returns the fraction of pixels within 2/255 of case `name`'s Mesa
/// render and the largest difference; `None` without a Vulkan device.
fn compare(name: &str, scene: &Scene, label: &str) -> Option<(f64, f32, Vec<String>)> {
    let (ours, variants) = render(scene)?;
    common::save_png(&ours, &format!("gl-colors-{name}-{label}"));
    let gl = reference(name);
    let within = common::fraction_within(&gl, &ours, 2.0 / 255.0 + 1e-6);
    let worst = gl
        .pixels
        .iter()
        .zip(&ours.pixels)
        .map(|(a, b)| (a.truncate() - b.truncate()).abs().max_element())
        .fold(0.0f32, f32::max);
    eprintln!(
        "{name} ({label}): {:.3}% within 2/255, max {:.1}/255",
        within * 100.0,
        worst * 255.0
    );
    Some((within, worst, variants))
}

fn check(name: &str) {
    let scene = load(name);
    assert!(scene.objects[0].mesh.colors.is_some(), "{name}: no colours");
    let Some((within, worst, variants)) = compare(name, &scene, "actual") else {
        return;
    };
    assert!(
        variants.iter().all(|v| v.contains("+vertex_color")),
        "{variants:?}"
    );
    assert!(
        within >= 0.99,
        "{name}: {:.3}% within 2/255",
        within * 100.0
    );
    assert!(
        worst <= 4.0 / 255.0 + 1e-6,
        "{name}: max {}/255",
        worst * 255.0
    );
    // Without colour material the colours are ignored (OpenGL's default), and the vertex
    // colour code is not even in the shader.
    let mut off = scene.clone();
    off.settings.color_material = None;
    if let Some((within, _, variants)) = compare(name, &off, "off") {
        assert!(
            variants.iter().all(|v| !v.contains("vertex_color")),
            "{variants:?}"
        );
        assert!(
            within < 0.9,
            "{name} matches without colour material: {within}"
        );
    }
}

#[test]
fn ambient_and_diffuse_matches_opengl() {
    check("ambient_and_diffuse_sphere");
}

#[test]
fn diffuse_under_the_material_ambient_matches_opengl() {
    check("diffuse_quad");
}

#[test]
fn specular_matches_opengl() {
    check("specular_sphere");
}

#[test]
fn emission_matches_opengl() {
    check("emission_quad");
}

#[test]
fn back_face_colour_material_with_two_sided_lighting_matches_opengl() {
    check("back_two_sided_bowl");
    // The front face's material does not track the colour: tracking both faces changes the
    // outside.
    let mut both = load("back_two_sided_bowl");
    both.settings.color_material.as_mut().expect("on").face =
        illum::scene::ColorMaterialFace::FrontAndBack;
    if let Some((within, _, _)) = compare("back_two_sided_bowl", &both, "both") {
        assert!(within < 0.9, "the front face tracks the colour: {within}");
    }
}

// GL_BACK in the modes Mesa 22.3.6 renders wrongly directly: the references are Mesa's renders
// of the mirrored scene (GL_FRONT on reversed triangles with negated normals, the same colours
// by OpenGL 2.1 §2.14.1; see tests/data/gl-colors/README.md).

#[test]
fn back_face_ambient_colour_material_matches_opengl() {
    check("back_ambient_bowl");
}

#[test]
fn back_face_diffuse_colour_material_matches_opengl() {
    check("back_diffuse_bowl");
}

#[test]
fn back_face_specular_colour_material_matches_opengl() {
    check("back_specular_bowl");
}

#[test]
fn back_face_ambient_and_diffuse_colour_material_matches_opengl() {
    check("back_ambient_and_diffuse_bowl");
    // Only the back material tracks the colour: tracking the front one too changes the outside.
    let mut both = load("back_ambient_and_diffuse_bowl");
    both.settings.color_material.as_mut().expect("on").face =
        illum::scene::ColorMaterialFace::FrontAndBack;
    if let Some((within, _, _)) = compare("back_ambient_and_diffuse_bowl", &both, "both") {
        assert!(within < 0.9, "the front face tracks the colour: {within}");
    }
}

#[test]
fn flat_shading_takes_the_last_vertex_colour_as_opengl() {
    check("flat_sphere");
}

/// The other variants that read colours compile, validate and use them: per-pixel Phong and
/// face-normal flat shading come much closer to Mesa's Gouraud render of the smooth sphere
/// with the colours than without (they differ from Gouraud at the highlight and the facets),
/// and with lighting off every pixel shows a colour inside the range of the mesh's own.
#[test]
fn phong_face_normal_and_unlit_variants_read_the_colours() {
    let name = "ambient_and_diffuse_sphere";
    let mut phong = load(name);
    phong.settings.shading = illum::scene::Shading::Phong;
    let mut phong_off = phong.clone();
    phong_off.settings.color_material = None;
    let on = compare(name, &phong, "phong");
    let off = compare(name, &phong_off, "phong-off").map(|r| r.0);
    if let (Some((on, _, variants)), Some(off)) = (on, off) {
        assert!(variants[0].starts_with("phong_shading") && variants[0].contains("+vertex_color"));
        assert!(on > off + 0.2, "Phong: {on} with colours, {off} without");
    }
    let mut face = load(name);
    face.settings.shading = illum::scene::Shading::Flat;
    face.settings.flat_source = illum::scene::FlatSource::FaceNormal;
    let mut face_off = face.clone();
    face_off.settings.color_material = None;
    // Facets against Gouraud: the mean difference, not the share of exact pixels, tells.
    let gl = reference(name);
    let mean_error = |scene: &Scene| -> Option<f32> {
        let (img, _) = render(scene)?;
        let sum: f32 = gl
            .pixels
            .iter()
            .zip(&img.pixels)
            .map(|(a, b)| (a.truncate() - b.truncate()).abs().element_sum())
            .sum();
        Some(sum / (3 * img.pixels.len()) as f32)
    };
    if let (Some(on), Some(off)) = (mean_error(&face), mean_error(&face_off)) {
        eprintln!("face-normal flat: mean error {on} with colours, {off} without");
        assert!(
            on < 0.5 * off,
            "face-normal flat: {on} with colours, {off} without"
        );
    }
    let mut unlit = load(name);
    unlit.light_model.lighting = false;
    let Some((img, variants)) = render(&unlit) else {
        return;
    };
    assert_eq!(variants, ["unlit+vertex_color"]);
    let colors = unlit.objects[0].mesh.colors.as_ref().expect("colours");
    let lo = colors.iter().fold(Vec4::ONE, |a, c| a.min(*c)).truncate();
    let hi = colors.iter().fold(Vec4::ZERO, |a, c| a.max(*c)).truncate();
    let background = unlit.settings.background.truncate();
    let mut shown = 0;
    for p in &img.pixels {
        let c = p.truncate();
        if (c - background).abs().max_element() < 1e-3 {
            continue;
        }
        shown += 1;
        let slack = 1.0 / 255.0;
        assert!(
            c.cmpge(lo - slack).all() && c.cmple(hi + slack).all(),
            "{c} outside {lo}..{hi}"
        );
    }
    assert!(shown > 1000, "{shown} pixels drawn");
}
