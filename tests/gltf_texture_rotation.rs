//! KHR_texture_transform's rotation and texture coordinate sets in both renderers: a glTF
//! written here (a unit quad filling an orthographic view, a 2×2 texture of four colours,
//! nearest filtering, the transform rotating by 90°) is drawn unlit, and every pixel must show
//! the texel that the extension's matrix `T · R · S` (its specification's column-major form,
//! evaluated here in f64) maps the pixel centre's coordinates to, times the material's diffuse
//! colour. Without the rotation the quad shows the texture unturned and three quarters of the
//! pixels differ. The same holds with the coordinates in TEXCOORD_1 (TEXCOORD_0 all zeros,
//! which would show one texel everywhere), read through the texture's `texCoord: 1` or the
//! transform's `texCoord` override.

mod common;
mod gltf_support;

use std::io::Cursor;

use base64::Engine;
use gltf_support::glb;
use illum::image::Image;
use illum::scene::texture::srgb_decode;
use serde_json::json;

const SIZE: u32 = 8;
const TEXELS: [[u8; 3]; 4] = [[255, 0, 0], [0, 255, 0], [0, 0, 255], [255, 255, 255]];

/// The quad's corners: positions in the z = 0 plane and their TEXCOORD_0.
const CORNERS: [([f32; 3], [f32; 2]); 4] = [
    ([0.0, 0.0, 0.0], [0.0, 1.0]),
    ([1.0, 0.0, 0.0], [1.0, 1.0]),
    ([0.0, 1.0, 0.0], [0.0, 0.0]),
    ([1.0, 1.0, 0.0], [1.0, 0.0]),
];

fn texture_uri() -> String {
    let img = image::RgbImage::from_fn(2, 2, |x, y| image::Rgb(TEXELS[(y * 2 + x) as usize]));
    let mut bytes = Vec::new();
    img.write_to(&mut Cursor::new(&mut bytes), image::ImageFormat::Png)
        .unwrap();
    format!(
        "data:image/png;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bytes)
    )
}

/// Where the quad's coordinates are: TEXCOORD_0, or TEXCOORD_1 read by `texCoord: 1`, or
/// TEXCOORD_1 read by KHR_texture_transform's `texCoord` override.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Set {
    Zero,
    One,
    Override,
}

fn write_gltf(dir: &std::path::Path, rotation: f64, set: Set) -> std::path::PathBuf {
    let mut bin = Vec::new();
    for (p, _) in CORNERS {
        p.iter().for_each(|v| bin.extend(v.to_le_bytes()));
    }
    for (_, uv) in CORNERS {
        let uv = if set == Set::Zero { uv } else { [0.0; 2] };
        uv.iter().for_each(|v| bin.extend(v.to_le_bytes()));
    }
    bin.extend([0u8, 1, 2, 3]);
    for (_, uv) in CORNERS {
        uv.iter().for_each(|v| bin.extend(v.to_le_bytes()));
    }
    let mut transform = json!({"rotation": rotation});
    if set == Set::Override {
        transform["texCoord"] = json!(1);
    }
    let tex_coord = if set == Set::One { 1 } else { 0 };
    let json = json!({
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_texture_transform"],
        "extensionsRequired": ["KHR_texture_transform"],
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [
            {"name": "quad", "mesh": 0},
            {"name": "ortho", "camera": 0, "translation": [0.5, 0.5, 1.0]}
        ],
        "cameras": [{"type": "orthographic",
                     "orthographic": {"xmag": 0.5, "ymag": 0.5, "znear": 0.1, "zfar": 10.0}}],
        "materials": [{"pbrMetallicRoughness": {
            "baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0,
            "baseColorTexture": {"index": 0, "texCoord": tex_coord, "extensions":
                {"KHR_texture_transform": transform}}}}],
        "samplers": [{"magFilter": 9728, "minFilter": 9728}],
        "textures": [{"source": 0, "sampler": 0}],
        "images": [{"uri": texture_uri()}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1, "TEXCOORD_1": 3},
                                    "indices": 2, "mode": 5, "material": 0}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 2, "componentType": 5121, "count": 4, "type": "SCALAR"},
            {"bufferView": 3, "componentType": 5126, "count": 4, "type": "VEC2"}
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 48},
            {"buffer": 0, "byteOffset": 48, "byteLength": 32},
            {"buffer": 0, "byteOffset": 80, "byteLength": 4},
            {"buffer": 0, "byteOffset": 84, "byteLength": 32}
        ],
        "buffers": [{"byteLength": 116}]
    });
    let path = dir.join("rotated.glb");
    std::fs::write(&path, glb(&json, &bin)).unwrap();
    path
}

/// The scene unlit at SIZE × SIZE: each pixel shows diffuse × texel.
fn load(dir: &std::path::Path, rotation: f64, set: Set) -> illum::scene::Scene {
    let mut scene = illum::scene::load_gltf(&write_gltf(dir, rotation, set)).unwrap();
    scene.light_model.lighting = false;
    scene.settings.width = SIZE;
    scene.settings.height = SIZE;
    scene
}

/// The texel (linear) that pixel `(px, py)` shows: its centre's world point on the quad (the
/// view is the unit square, y up), the texture coordinates there (linear across the quad),
/// then KHR_texture_transform's `T · R · S` with the specification's
/// `R = mat3(cos, −sin, 0, sin, cos, 0, 0, 0, 1)` (columns), wrapped by REPEAT.
fn expected_texel(px: u32, py: u32, rotation: f64) -> [f32; 3] {
    let x = (px as f64 + 0.5) / SIZE as f64;
    let y = 1.0 - (py as f64 + 0.5) / SIZE as f64;
    let (u, v) = (x, 1.0 - y);
    let (c, s) = (rotation.cos(), rotation.sin());
    // Column 0 is (c, −s), column 1 is (s, c): R · (u, v) = (c·u + s·v, −s·u + c·v).
    let (su, sv) = (c * u + s * v, -s * u + c * v);
    let texel = |t: f64| ((t * 2.0).floor() as i64).rem_euclid(2) as usize;
    TEXELS[texel(sv) * 2 + texel(su)].map(srgb_decode)
}

fn check(img: &Image, scene: &illum::scene::Scene, rotation: f64, renderer: &str) {
    let kd = scene.objects[0].material.front.diffuse;
    let mut wrong = 0;
    for py in 0..SIZE {
        for px in 0..SIZE {
            let want = expected_texel(px, py, rotation);
            let p = img.get(px, py);
            let got = [p.x / kd.x, p.y / kd.y, p.z / kd.z];
            if (0..3).any(|k| (got[k] - want[k]).abs() > 2.5 / 255.0) {
                wrong += 1;
                eprintln!("{renderer}: pixel ({px}, {py}) {got:?}, expected {want:?}");
            }
        }
    }
    assert_eq!(wrong, 0, "{renderer}: {wrong} pixels show the wrong texel");
}

#[test]
fn a_quarter_turn_maps_each_texel_where_the_extension_says_in_both_renderers() {
    let rotation = std::f64::consts::FRAC_PI_2;
    // The rotation matters: unturned, most pixels show another texel.
    let moved = (0..SIZE * SIZE)
        .filter(|i| {
            let (x, y) = (i % SIZE, i / SIZE);
            expected_texel(x, y, rotation) != expected_texel(x, y, 0.0)
        })
        .count();
    assert!(moved >= 48, "{moved}");
    let mut renderer = common::renderer(&common::options());
    for set in [Set::Zero, Set::One, Set::Override] {
        let dir = tempfile::tempdir().unwrap();
        let scene = load(dir.path(), rotation, set);
        let t = scene.objects[0].material.front.textures.as_ref().unwrap();
        assert_eq!(t.diffuse.as_ref().unwrap().uv_rotation, rotation as f32);
        let opts = illum::trace::TraceOptions {
            spp: 4,
            threads: Some(2),
            progress: false,
            ..illum::trace::TraceOptions::from_scene(&scene)
        };
        let traced = illum::trace::render(&scene, &opts).unwrap().rendered.color;
        check(&traced, &scene, rotation, &format!("path tracer, {set:?}"));
        if let Some(r) = renderer.as_mut() {
            let gpu = r.upload(&scene).expect("upload");
            let local = r.render(&gpu).expect("render").rendered.color;
            check(&local, &scene, rotation, &format!("local, {set:?}"));
        }
    }
}
