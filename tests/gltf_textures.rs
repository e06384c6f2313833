//! glTF textures: baseColorTexture and emissiveTexture with their samplers, an image in a
//! `data:` URI and one in a file next to the document, KHR_texture_transform's offset and
//! scale (its rotation and TEXCOORD_1: tests/gltf_texture_rotation.rs), a third texCoord set
//! and a material whose textures read two sets refused by name, and alphaMode MASK / BLEND as
//! the cut-out.

mod gltf_support;

use std::io::Cursor;

use base64::Engine;
use gltf_support::*;
use illum::scene::texture::{ColorSpace, MagFilter, MinFilter, Wrap};
use serde_json::json;

fn png_data_uri() -> String {
    let img = image::RgbaImage::from_pixel(4, 4, image::Rgba([10, 20, 30, 128]));
    let mut bytes = Vec::new();
    img.write_to(&mut Cursor::new(&mut bytes), image::ImageFormat::Png)
        .unwrap();
    format!(
        "data:image/png;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bytes)
    )
}

#[test]
fn base_colour_texture_with_sampler_transform_and_mask() {
    let scene = load_edited(|j| {
        let m = &mut j["materials"][0];
        m["pbrMetallicRoughness"]["baseColorTexture"] = json!({
            "index": 0,
            "extensions": {"KHR_texture_transform": {"offset": [0.5, 0.25], "scale": [2.0, 3.0]}}
        });
        m["alphaMode"] = json!("MASK");
        m["alphaCutoff"] = json!(0.3);
        j["extensionsUsed"] = json!(["KHR_texture_transform", "KHR_materials_emissive_strength"]);
        j["extensionsRequired"] = json!(["KHR_texture_transform"]);
        j["samplers"] =
            json!([{"magFilter": 9728, "minFilter": 9984, "wrapS": 33648, "wrapT": 33071}]);
        j["textures"] = json!([{"source": 0, "sampler": 0}]);
        j["images"] = json!([{"uri": png_data_uri()}]);
    })
    .unwrap();
    let m = &object(&scene, "child").material.front;
    let t = m.textures.as_ref().expect("textured");
    assert_eq!(t.alpha_cutoff, Some(0.3));
    let d = t.diffuse.as_ref().unwrap();
    assert_eq!(d.uv_scale, [2.0, 3.0]);
    assert_eq!(d.uv_offset, [0.5, 0.25]);
    assert_eq!(d.sampler.mag_filter, MagFilter::Nearest);
    assert_eq!(d.sampler.min_filter, MinFilter::NearestMipmapNearest);
    assert_eq!(d.sampler.wrap_s, Wrap::MirroredRepeat);
    assert_eq!(d.sampler.wrap_t, Wrap::ClampToEdge);
    assert_eq!(d.image.color_space, ColorSpace::Srgb);
    assert_eq!((d.image.width(), d.image.height()), (4, 4));
    assert_eq!(d.image.texel(0, 1, 1)[3], 128.0 / 255.0);
    // The factor stays in the material (its energy-conserving Phong reading, base·(1 − m)·0.96):
    // the texture multiplies it.
    let factor = glam::Vec3::new(0.75, 0.5745, 0.252) * 0.96;
    assert!(close(m.diffuse, factor, 1e-6), "{}", m.diffuse);
}

#[test]
fn emissive_texture_from_a_file_next_to_the_document_and_blend_as_mask() {
    let dir = tempfile::tempdir().unwrap();
    image::RgbImage::from_pixel(2, 2, image::Rgb([255, 0, 0]))
        .save(dir.path().join("glow.png"))
        .unwrap();
    let mut j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(data("lights_camera.gltf")).unwrap())
            .unwrap();
    j["materials"][0]["emissiveTexture"] = json!({"index": 0});
    j["textures"] = json!([{"source": 0}]);
    j["images"] = json!([{"uri": "glow.png"}]);
    let path = dir.path().join("glow.gltf");
    std::fs::write(&path, serde_json::to_vec(&j).unwrap()).unwrap();
    let scene = illum::scene::load_gltf(&path).unwrap();
    let t = object(&scene, "child")
        .material
        .front
        .textures
        .clone()
        .unwrap();
    let e = t.emission.as_ref().unwrap();
    assert_eq!(e.image.texel(0, 0, 0)[0], 1.0);
    // No sampler: linear, trilinear, repeat.
    assert_eq!(e.sampler.min_filter, MinFilter::LinearMipmapLinear);
    assert_eq!(e.sampler.wrap_s, Wrap::Repeat);
    // The base file's material is BLEND: drawn as MASK at 0.5.
    assert_eq!(t.alpha_cutoff, Some(0.5));
}

#[test]
fn a_third_uv_set_and_mixed_sets_are_refused_by_name() {
    let (field, message) = invalid_field(load_edited(|j| {
        j["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] =
            json!({"index": 0, "texCoord": 2});
        j["textures"] = json!([{"source": 0}]);
        j["images"] = json!([{"uri": png_data_uri()}]);
    }));
    assert!(field.ends_with("baseColorTexture.texCoord"), "{field}");
    assert!(message.contains("TEXCOORD_2"), "{message}");
    let (field, message) = invalid_field(load_edited(|j| {
        j["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = json!({"index": 0});
        j["materials"][0]["emissiveTexture"] = json!({"index": 0, "texCoord": 1});
        j["textures"] = json!([{"source": 0}]);
        j["images"] = json!([{"uri": png_data_uri()}]);
    }));
    assert!(field.ends_with("emissiveTexture.texCoord"), "{field}");
    assert!(
        message.contains("TEXCOORD_1") && message.contains("TEXCOORD_0"),
        "{message}"
    );
}
