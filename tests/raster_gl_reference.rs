//! illum's Vulkan renders of the OpenGL reference scenes (Mesa 22.3.6 llvmpipe fixed-function
//! GL, see tests/data/gl/README.md) must match the real thing: at least 99 % of pixels within
//! 2/255 per channel and a FLIP mean below 0.01. The 1 % allowance covers triangle-edge pixels,
//! where the two rasterisers may round coverage differently.

mod common;

use common::gl_reference::{self, SCENES};

fn check(name: &str, file: &str) {
    check_with(name, file, common::options());
}

fn check_with(name: &str, file: &str, opts: illum::raster::RasterOptions) {
    let Some(mut r) = common::renderer(&opts) else {
        return;
    };
    let scene = gl_reference::load(name);
    let gpu = r.upload(&scene).expect("upload");
    let ours = r.render(&gpu).expect("render").rendered.color;
    let reference = gl_reference::reference_image(name, file);
    common::save_png(&ours, &format!("gl-{name}-actual"));
    let within = common::fraction_within(&reference, &ours, 2.0 / 255.0 + 1e-6);
    let flip = common::flip_mean(&reference, &ours);
    eprintln!(
        "{name}/{file}: {:.4}% within 2/255, FLIP mean {flip:.5}",
        within * 100.0
    );
    assert!(
        within >= 0.99,
        "{name}: only {:.3}% of pixels within 2/255",
        within * 100.0
    );
    assert!(flip < 0.01, "{name}: FLIP mean {flip}");
}

#[test]
fn a_brass_matches_opengl() {
    check(SCENES[0], "render_rgb16.png");
}

#[test]
fn e_spotlight_matches_opengl() {
    check(SCENES[1], "render_rgb16.png");
}

#[test]
fn i_two_side_on_matches_opengl() {
    check(SCENES[2], "render_rgb16.png");
}

#[test]
fn k_flat_last_vertex_matches_opengl() {
    check(SCENES[3], "render_rgb16.png");
}

#[test]
fn a_brass_matches_the_8_bit_render() {
    check(SCENES[0], "render_rgb8.png");
}

/// The UNORM colour formats (for clamped output) match too: 8-bit against GL's RGBA8 render,
/// 16-bit against the 16-bit PNG.
#[test]
fn unorm_formats_match_opengl() {
    use illum::raster::{ColorFormat, RasterOptions};
    for (format, file) in [
        (ColorFormat::Rgba8, "render_rgb8.png"),
        (ColorFormat::Rgba16, "render_rgb16.png"),
    ] {
        for name in [SCENES[1], SCENES[2]] {
            let opts = RasterOptions {
                color_format: format,
                ..common::options()
            };
            check_with(name, file, opts);
        }
    }
}

/// The default colour format, `Auto`, is 16-bit UNORM for clamped output, and matches too.
#[test]
fn auto_format_is_16_bit_when_clamped_and_matches_opengl() {
    use illum::raster::{ColorFormat, RasterOptions};
    let opts = RasterOptions {
        color_format: ColorFormat::Auto,
        ..common::options()
    };
    let Some(r) = common::renderer(&opts) else {
        return;
    };
    assert_eq!(r.options().color_format, ColorFormat::Rgba16);
    check_with(SCENES[0], "render_rgb16.png", opts);
}

/// The flat reference really depends on the provoking vertex: the first-vertex convention
/// must not match it (so the last-vertex match above is not an accident).
#[test]
fn first_vertex_flat_differs_from_opengl_default() {
    let Some(mut r) = common::renderer(&common::options()) else {
        return;
    };
    let mut scene = gl_reference::load("k_flat_last_vertex");
    scene.settings.flat_source = illum::scene::FlatSource::FirstVertex;
    let gpu = r.upload(&scene).unwrap();
    let ours = r.render(&gpu).unwrap().rendered.color;
    let reference = gl_reference::reference_image("k_flat_last_vertex", "render_rgb16.png");
    let within = common::fraction_within(&reference, &ours, 2.0 / 255.0 + 1e-6);
    assert!(within < 0.9, "first vertex matched {:.2}%", within * 100.0);
}

/// Likewise two-sided lighting: one-sided lighting must not match the two-sided reference.
#[test]
fn one_sided_lighting_differs_from_two_sided_reference() {
    let Some(mut r) = common::renderer(&common::options()) else {
        return;
    };
    let mut scene = gl_reference::load("i_two_side_on");
    scene.light_model.two_sided = false;
    let gpu = r.upload(&scene).unwrap();
    let ours = r.render(&gpu).unwrap().rendered.color;
    let reference = gl_reference::reference_image("i_two_side_on", "render_rgb16.png");
    let within = common::fraction_within(&reference, &ours, 2.0 / 255.0 + 1e-6);
    assert!(within < 0.9, "one-sided matched {:.2}%", within * 100.0);
}
