//! Vertex colours through `GL_COLOR_MATERIAL` against Mesa's real fixed-function OpenGL
//! (tests/data/gl-colors/, made by its make_references.py with OSMesa + PyOpenGL): each
//! `glColorMaterial` mode, the front, back and both faces with two-sided lighting (`GL_BACK`
//! in every mode), Gouraud and flat shading, the colours read from OBJ's `v x y z r g b`. Each
//! must have at least 99 % of pixels within 2/255 and none off by more than 4/255, in an 8-bit
//! target as GL's, and must not match with colour material turned off. Cut-outs by the vertex
//! colour's alpha (glTF's MASK with `COLOR_0`), lit and unlit, against Mesa's alpha test, in
//! every shading mode, in the path tracer and from a glTF file.

mod common;
mod gltf_support;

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
    let Some(scene) = check_matches(name) else {
        return;
    };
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

/// Case `name` matches Mesa's render with its vertex colours read; its scene, `None` without
/// a Vulkan device.
fn check_matches(name: &str) -> Option<Scene> {
    let scene = load(name);
    assert!(scene.objects[0].mesh.colors.is_some(), "{name}: no colours");
    let (within, worst, variants) = compare(name, &scene, "actual")?;
    assert!(
        variants.iter().all(|v| v.contains("+vertex_color")),
        "{variants:?}"
    );
    common::assert_matches_mesa_8bit(name, within, worst);
    Some(scene)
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

/// With lighting off, flat shading still shows one colour per triangle: its last vertex's, as
/// it is (GL 2.1 §2.14.7), not the colours interpolated across it.
#[test]
fn flat_shading_with_lighting_off_takes_the_last_vertex_colour_as_opengl() {
    let name = "flat_unlit_sphere";
    let Some(scene) = check_matches(name) else {
        return;
    };
    let mut smooth = scene.clone();
    smooth.settings.shading = illum::scene::Shading::Gouraud;
    if let Some((within, _, variants)) = compare(name, &smooth, "smooth") {
        assert!(
            variants.iter().all(|v| v.starts_with("unlit+")),
            "{variants:?}"
        );
        assert!(within < 0.9, "interpolated colours match: {within}");
    }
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

/// Case `name` without its cut-out (`alpha_cutoff` removed).
fn uncut(name: &str) -> Scene {
    let mut scene = load(name);
    let m = &mut scene.objects[0].material.front;
    assert!(
        m.textures
            .as_ref()
            .is_some_and(|t| t.alpha_cutoff.is_some())
    );
    m.textures = None;
    scene
}

/// Whether each pixel of `img` shows something: not the background colour (Mesa's render),
/// or a fragment alpha above 0 where `background.w` was 0 (illum's).
fn kept_by_colour(img: &Image, background: Vec4) -> Vec<bool> {
    let bg = background.truncate();
    img.pixels
        .iter()
        .map(|p| (p.truncate() - bg).abs().max_element() >= 1.0 / 255.0)
        .collect()
}

fn kept_by_alpha(img: &Image) -> Vec<bool> {
    img.pixels.iter().map(|p| p.w > 0.0).collect()
}

fn count_differing(a: &[bool], b: &[bool]) -> usize {
    a.iter().zip(b).filter(|(a, b)| a != b).count()
}

/// glTF's MASK by `COLOR_0`'s alpha, as OpenGL cuts it: under a diffuse colour-material mode the
/// vertex colour's alpha is the lit alpha (and with lighting off the colour is shown as it is,
/// alpha included), and `glAlphaFunc(GL_GEQUAL, 0.5)` cuts the third of the triangles whose
/// alpha is below it. Both cases match Mesa, and neither matches without the cut-out.
#[test]
fn vertex_colour_alpha_cuts_out_as_opengl() {
    for name in ["mask_quad", "mask_unlit_quad"] {
        if check_matches(name).is_none() {
            return;
        }
        let (within, _, _) = compare(name, &uncut(name), "uncut").expect("renders");
        assert!(within < 0.9, "{name} matches without its cut-out: {within}");
    }
}

/// The vertex-alpha cut-out in the other shading modes (per-pixel Phong, flat from the last
/// vertex and from the face normal) and in the path tracer cuts the triangles Mesa's Gouraud
/// render cuts: each triangle's alpha lies on one side of the cutoff.
#[test]
fn vertex_colour_alpha_cuts_the_same_holes_in_every_mode_and_in_the_path_tracer() {
    use illum::scene::{FlatSource, Shading};
    for name in ["mask_quad", "mask_unlit_quad"] {
        let mut scene = load(name);
        let expected = kept_by_colour(&reference(name), scene.settings.background);
        let holes = expected.iter().filter(|&&k| !k).count();
        assert!(holes > expected.len() / 5, "{name}: {holes} holes");
        scene.settings.background.w = 0.0;
        for (shading, source) in [
            (Shading::Gouraud, FlatSource::LastVertex),
            (Shading::Phong, FlatSource::LastVertex),
            (Shading::Flat, FlatSource::LastVertex),
            (Shading::Flat, FlatSource::FaceNormal),
        ] {
            let mut s = scene.clone();
            s.settings.shading = shading;
            s.settings.flat_source = source;
            let Some((img, _)) = render(&s) else {
                return;
            };
            let differ = count_differing(&kept_by_alpha(&img), &expected);
            assert!(
                differ <= 2,
                "{name} {shading:?} {source:?}: {differ} pixels cut differently"
            );
            if shading == Shading::Gouraud {
                // Radius 2: the triangles' 45° corners (see tests/common/holes.rs).
                common::holes::assert_same_holes(name, &s, &img, 2, 0);
            }
        }
    }
}

/// A glTF file with `alphaMode: MASK` whose holes come from `COLOR_0`'s alpha alone (no
/// texture; base alpha = baseColorFactor.a × COLOR_0.a), imported as it is: both renderers cut
/// the triangles Mesa cuts in `mask_quad`, drawn from the same camera.
#[test]
fn a_gltf_mask_by_color_0_alpha_cuts_out_in_both_renderers() {
    let toml = load("mask_quad");
    let mesh = &toml.objects[0].mesh;
    let colors = mesh.colors.as_ref().expect("colours");
    let factor = 0.9;
    let mut bin = Vec::new();
    let floats = |bin: &mut Vec<u8>, v: &[f32]| bin.extend(v.iter().flat_map(|x| x.to_le_bytes()));
    for p in &mesh.positions {
        floats(&mut bin, &p.to_array());
    }
    for n in &mesh.normals {
        floats(&mut bin, &n.to_array());
    }
    for c in colors {
        floats(&mut bin, &c.to_array());
    }
    for t in &mesh.indices {
        bin.extend(t.iter().flat_map(|i| i.to_le_bytes()));
    }
    let n = mesh.positions.len();
    let json = serde_json::json!({
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "mask", "mesh": 0}],
        "materials": [{"alphaMode": "MASK", "alphaCutoff": 0.5,
            "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, factor],
                                     "metallicFactor": 0.0, "roughnessFactor": 0.5}}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "COLOR_0": 2},
                                    "indices": 3, "material": 0}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": n, "type": "VEC3",
             "min": [-1.0, -1.0, 0.0], "max": [1.0, 1.0, 0.0]},
            {"bufferView": 1, "componentType": 5126, "count": n, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": n, "type": "VEC4"},
            {"bufferView": 3, "componentType": 5125, "count": 3 * mesh.indices.len(),
             "type": "SCALAR"}
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 12 * n},
            {"buffer": 0, "byteOffset": 12 * n, "byteLength": 12 * n},
            {"buffer": 0, "byteOffset": 24 * n, "byteLength": 16 * n},
            {"buffer": 0, "byteOffset": 40 * n, "byteLength": 12 * mesh.indices.len()}
        ],
        "buffers": [{"byteLength": bin.len()}]
    });
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mask.glb");
    std::fs::write(&path, gltf_support::glb(&json, &bin)).unwrap();
    let mut scene = illum::scene::load_gltf(&path).expect("loads");
    let imported = &scene.objects[0];
    assert_eq!(
        imported
            .material
            .front
            .textures
            .as_ref()
            .and_then(|t| t.alpha_cutoff),
        Some(0.5)
    );
    let alphas: Vec<f32> = imported
        .mesh
        .colors
        .as_ref()
        .expect("COLOR_0")
        .iter()
        .map(|c| c.w)
        .collect();
    for (got, c) in alphas.iter().zip(colors) {
        assert!((got - factor * c.w).abs() < 1e-6, "{got} for {}", c.w);
    }
    scene.camera = toml.camera.clone();
    scene.settings.width = toml.settings.width;
    scene.settings.height = toml.settings.height;
    scene.settings.background = toml.settings.background.truncate().extend(0.0);
    let expected = kept_by_colour(&reference("mask_quad"), toml.settings.background);
    let Some((img, variants)) = render(&scene) else {
        return;
    };
    assert!(variants[0].contains("+vertex_color"), "{variants:?}");
    let differ = count_differing(&kept_by_alpha(&img), &expected);
    assert!(differ <= 2, "{differ} pixels cut differently from Mesa's");
    common::holes::assert_same_holes("gltf mask", &scene, &img, 2, 0);
}
