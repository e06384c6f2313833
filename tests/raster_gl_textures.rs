//! illum's textured local renders against Mesa's real fixed-function OpenGL
//! (tests/data/gl-textures/, made by its make_references.py with OSMesa + PyOpenGL): the three
//! texture environments, the three wrap modes, GL_SEPARATE_SPECULAR_COLOR, and a grazing,
//! minified checkerboard floor with mipmapped filtering. Each must have at least 99 % of pixels
//! within 2/255 and none off by more than 4/255, in an 8-bit target as GL's.

mod common;

use std::path::PathBuf;

use glam::Vec4;
use illum::image::Image;
use illum::raster::{ColorFormat, RasterOptions};

fn folder(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/gl-textures")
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

fn check(name: &str) {
    let opts = RasterOptions {
        color_format: ColorFormat::Rgba8,
        ..common::options()
    };
    let Some(mut r) = common::renderer(&opts) else {
        return;
    };
    let scene = illum::scene::load_scene(folder(name).join("scene.toml")).expect("scene");
    let gpu = r.upload(&scene).expect("upload");
    let ours = r.render(&gpu).expect("render").rendered.color;
    common::save_png(&ours, &format!("gl-textures-{name}-actual"));
    let gl = reference(name);
    let within = common::fraction_within(&gl, &ours, 2.0 / 255.0 + 1e-6);
    let worst = gl
        .pixels
        .iter()
        .zip(&ours.pixels)
        .map(|(a, b)| (a.truncate() - b.truncate()).abs().max_element())
        .fold(0.0f32, f32::max);
    eprintln!(
        "{name}: {:.3}% within 2/255, max {:.1}/255",
        within * 100.0,
        worst * 255.0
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
}

#[test]
fn modulate_with_repeat_matches_opengl() {
    check("modulate_repeat");
}

#[test]
fn replace_with_clamp_to_edge_and_nearest_matches_opengl() {
    check("replace_clamp");
}

#[test]
fn decal_with_mirrored_repeat_matches_opengl() {
    check("decal_mirrored");
}

#[test]
fn separate_specular_color_matches_opengl() {
    check("separate_specular");
}

#[test]
fn grazing_floor_with_linear_mipmap_linear_matches_opengl() {
    check("floor_trilinear");
}

#[test]
fn grazing_floor_with_nearest_mipmap_nearest_matches_opengl() {
    check("floor_nearest_mipmap");
}

#[test]
fn alpha_cutoff_matches_the_opengl_alpha_test() {
    check("cutout_alpha_test");
}
