//! illum's textured local renders against Mesa's real fixed-function OpenGL
//! (tests/data/gl-textures/, made by its make_references.py with OSMesa + PyOpenGL): the three
//! texture environments, the three wrap modes, GL_SEPARATE_SPECULAR_COLOR, and a grazing,
//! minified checkerboard floor with mipmapped filtering, and opacity textures cutting out
//! (baked into the texture's alpha, on a second texture unit, alone, and from an MTL's
//! `map_d`). Each must have at least 99 % of pixels within 2/255 and none off by more than
//! 4/255, in an 8-bit target as GL's.

mod common;

use std::path::PathBuf;
use std::sync::Arc;

use glam::Vec4;
use illum::image::Image;
use illum::raster::{ColorFormat, RasterOptions};
use illum::scene::texture::MaterialTextures;
use illum::scene::{FlatSource, Scene, Shading};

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
    let color = r.render(&gpu).expect("render").rendered.color;
    Some((color, gpu.variant_names()))
}

/// The largest channel difference at each pixel.
fn differences(a: &Image, b: &Image) -> Vec<f32> {
    a.pixels
        .iter()
        .zip(&b.pixels)
        .map(|(a, b)| (a.truncate() - b.truncate()).abs().max_element())
        .collect()
}

/// Renders `scene` and returns its image, the fraction of pixels within 2/255 of case
/// `name`'s Mesa render, the largest difference and the shader variants.
fn compare(name: &str, scene: &Scene, label: &str) -> Option<(Image, f64, f32, Vec<String>)> {
    let (ours, variants) = render(scene)?;
    common::save_png(&ours, &format!("gl-textures-{name}-{label}"));
    let gl = reference(name);
    let within = common::fraction_within(&gl, &ours, 2.0 / 255.0 + 1e-6);
    let worst = differences(&gl, &ours).into_iter().fold(0.0f32, f32::max);
    eprintln!(
        "{name} ({label}): {:.3}% within 2/255, max {:.1}/255",
        within * 100.0,
        worst * 255.0
    );
    Some((ours, within, worst, variants))
}

fn check(name: &str) -> Option<Vec<String>> {
    let (_, within, worst, variants) = compare(name, &load(name), "actual")?;
    common::assert_matches_mesa_8bit(name, within, worst);
    Some(variants)
}

/// The object's front textures, to change.
fn front_textures(scene: &mut Scene) -> &mut MaterialTextures {
    let t = scene.objects[0].material.front.textures.as_mut();
    Arc::make_mut(t.expect("textured"))
}

/// Case `name` has an opacity texture: it matches Mesa with it, its variant has the opacity
/// code, and without the opacity texture it does not match (the holes it cuts are gone).
fn check_opacity(name: &str) {
    let Some(variants) = check(name) else {
        return;
    };
    assert!(
        variants.iter().all(|v| v.contains("+opacity")),
        "{variants:?}"
    );
    let mut ignored = load(name);
    front_textures(&mut ignored).opacity = None;
    if let Some((_, within, _, variants)) = compare(name, &ignored, "ignored") {
        assert!(
            variants.iter().all(|v| !v.contains("opacity")),
            "{variants:?}"
        );
        assert!(
            within < 0.9,
            "{name} matches without its opacity texture: {within}"
        );
    }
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

#[test]
fn opacity_texture_matches_opengl_with_the_mask_baked_into_the_texture_alpha() {
    check_opacity("opacity_baked_modulate");
}

#[test]
fn opacity_texture_matches_opengl_on_a_second_texture_unit_under_decal() {
    check_opacity("opacity_unit_decal");
}

#[test]
fn opacity_texture_without_a_diffuse_texture_matches_opengl() {
    check_opacity("opacity_only");
    let scene = load("opacity_only");
    if let Some((_, variants)) = render(&scene) {
        assert!(
            variants.iter().all(|v| !v.contains("+texture")),
            "{variants:?}"
        );
    }
}

/// An OBJ whose MTL has `map_Kd` and `map_d`, loaded end to end (the MTL's material, maps with
/// OpenGL's default sampler, a cut-out at 0.5). Its filtering is linear, so a fragment's alpha
/// can lie within rounding of the cutoff, where Mesa's and illum's last bits decide: pixels
/// beyond 4/255 are allowed only where illum's renders with the cutoff 1/255 lower and higher
/// differ, and there must be few of them.
#[test]
fn mtl_map_d_cuts_out_as_opengl() {
    let name = "mtl_map_d";
    let scene = load(name);
    let t = scene.objects[0]
        .material
        .front
        .textures
        .as_deref()
        .expect("MTL maps");
    assert!(t.diffuse.is_some() && t.opacity.is_some(), "{t:?}");
    assert_eq!(t.alpha_cutoff, Some(0.5));
    let Some((ours, within, _, variants)) = compare(name, &scene, "actual") else {
        return;
    };
    assert!(
        variants
            .iter()
            .all(|v| v.contains("+texture+") && v.contains("+opacity")),
        "{variants:?}"
    );
    assert!(
        within >= 0.99,
        "{name}: {:.3}% within 2/255",
        within * 100.0
    );
    let at = |cutoff: f32| {
        let mut s = scene.clone();
        front_textures(&mut s).alpha_cutoff = Some(cutoff);
        render(&s).expect("renders").0
    };
    let near_cutoff = differences(&at(0.5 - 1.0 / 255.0), &at(0.5 + 1.0 / 255.0));
    let near = near_cutoff.iter().filter(|&&d| d > 0.0).count();
    assert!(
        near * 100 < ours.pixels.len(),
        "{near} pixels near the cutoff"
    );
    for (i, d) in differences(&reference(name), &ours).into_iter().enumerate() {
        assert!(
            d <= 4.0 / 255.0 + 1e-6 || near_cutoff[i] > 0.0,
            "pixel {i}: {}/255 off, not near the cutoff",
            d * 255.0
        );
    }
    let mut ignored = scene.clone();
    front_textures(&mut ignored).opacity = None;
    let (_, within, _, _) = compare(name, &ignored, "ignored").expect("renders");
    assert!(within < 0.9, "{name} matches without map_d: {within}");
}

/// The opacity code in the other vertex layouts: per-pixel Phong shading and face-normal flat
/// shading (three attributes before the coordinates) cut out the same pixels as Gouraud's
/// match of Mesa's render, since the alpha depends on the texture and the material alone.
#[test]
fn opacity_cuts_out_the_same_pixels_in_every_shading_mode() {
    let name = "opacity_only";
    let scene = load(name);
    let background = scene.settings.background.truncate();
    let cut = |img: &Image| -> Vec<bool> {
        img.pixels
            .iter()
            .map(|p| (p.truncate() - background).abs().max_element() < 1.0 / 255.0)
            .collect()
    };
    let expected = cut(&reference(name));
    let holes = expected.iter().filter(|&&c| c).count();
    assert!(holes > expected.len() / 10, "{holes} background pixels");
    for (shading, source) in [
        (Shading::Phong, FlatSource::LastVertex),
        (Shading::Flat, FlatSource::FaceNormal),
    ] {
        let mut s = scene.clone();
        s.settings.shading = shading;
        s.settings.flat_source = source;
        let Some((img, variants)) = render(&s) else {
            return;
        };
        assert!(
            variants.iter().all(|v| v.contains("+opacity")),
            "{variants:?}"
        );
        let differ = cut(&img)
            .iter()
            .zip(&expected)
            .filter(|(a, b)| a != b)
            .count();
        assert!(
            differ <= 2,
            "{shading:?} {source:?}: {differ} pixels cut differently"
        );
    }
}

/// Both renderers cut the same holes (tests/common/holes.rs).
#[test]
fn the_path_tracer_cuts_the_same_holes() {
    // Nearest texels only: with linear ones the tracer's samples, spread over the pixel, can
    // cross the filtered alpha's contour inside a pixel the local model keeps whole (6 of 3,331
    // interior pixels in `mtl_map_d`).
    for name in [
        "opacity_baked_modulate",
        "opacity_unit_decal",
        "opacity_only",
    ] {
        let mut scene = load(name);
        scene.settings.background.w = 0.0;
        let Some((local, _)) = render(&scene) else {
            return;
        };
        common::holes::assert_same_holes(name, &scene, &local, 1, 0);
    }
}
