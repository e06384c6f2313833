//! Helpers shared by the glTF test crates: the hand-written base file, edited copies of it, a
//! minimal GLB writer and a base64 decoder independent of the importer's.

// Each test crate that includes this module uses a different subset of it.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use glam::Vec3;
use illum::scene::{Object, Scene, SceneError, load_gltf};
use serde_json::{Value, json};

pub fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/gltf")
        .join(name)
}

pub fn base() -> Scene {
    load_gltf(&data("lights_camera.gltf")).expect("lights_camera.gltf loads")
}

pub fn close(a: Vec3, b: Vec3, eps: f32) -> bool {
    (a - b).abs().max_element() < eps
}

pub fn object<'a>(scene: &'a Scene, name: &str) -> &'a Object {
    scene
        .objects
        .iter()
        .find(|o| o.name == name)
        .unwrap_or_else(|| panic!("no object {name}"))
}

/// A minimal GLB writer: header, JSON chunk padded with spaces, BIN chunk padded with zeros.
pub fn glb(json: &Value, bin: &[u8]) -> Vec<u8> {
    let mut j = serde_json::to_vec(json).unwrap();
    while !j.len().is_multiple_of(4) {
        j.push(b' ');
    }
    let mut b = bin.to_vec();
    while !b.len().is_multiple_of(4) {
        b.push(0);
    }
    let total = 12 + 8 + j.len() + 8 + b.len();
    let mut out = Vec::new();
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((j.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(j);
    out.extend((b.len() as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(b);
    out
}

/// A unit quad as a triangle strip with u8 indices, an orthographic camera, a mirror material.
pub fn quad_glb() -> Vec<u8> {
    let mut bin = Vec::new();
    for v in [
        0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0,
    ] {
        bin.extend(v.to_le_bytes());
    }
    bin.extend([0u8, 1, 2, 3]);
    let json = json!({
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [
            {"name": "quad", "mesh": 0,
             "matrix": [2.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0,
                        0.0, 0.0, 2.0, 0.0, 4.0, 5.0, 6.0, 1.0]},
            {"name": "ortho", "camera": 0, "translation": [0.0, 0.0, 3.0]}
        ],
        "cameras": [{"type": "orthographic",
                     "orthographic": {"xmag": 2.0, "ymag": 1.0, "znear": 0.5, "zfar": 10.0}}],
        "materials": [{"pbrMetallicRoughness":
            {"baseColorFactor": [0.9, 0.9, 0.9, 1.0],
             "metallicFactor": 1.0, "roughnessFactor": 0.0}}],
        "meshes": [{"primitives": [
            {"attributes": {"POSITION": 0}, "indices": 1, "mode": 5, "material": 0}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]},
            {"bufferView": 1, "componentType": 5121, "count": 4, "type": "SCALAR"}
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 48},
            {"buffer": 0, "byteOffset": 48, "byteLength": 4}
        ],
        "buffers": [{"byteLength": 52}]
    });
    glb(&json, &bin)
}

/// Test-side base64 decoder (RFC 4648), independent of the importer's.
pub fn base64_decode(s: &str) -> Vec<u8> {
    let alphabet = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let vals: Vec<u32> = s
        .bytes()
        .filter(|&c| c != b'=')
        .map(|c| alphabet.iter().position(|&a| a == c).unwrap() as u32)
        .collect();
    let mut out = Vec::new();
    for chunk in vals.chunks(4) {
        let n = chunk.iter().fold(0u32, |acc, v| (acc << 6) | v) << (6 * (4 - chunk.len()));
        let bytes = n.to_be_bytes();
        out.extend(&bytes[1..chunk.len()]);
    }
    out
}

/// Writes the base file with `edit` applied and loads it.
pub fn load_edited(edit: impl FnOnce(&mut Value)) -> Result<Scene, SceneError> {
    let mut json: Value =
        serde_json::from_str(&std::fs::read_to_string(data("lights_camera.gltf")).unwrap())
            .unwrap();
    edit(&mut json);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("edited.gltf");
    std::fs::write(&path, serde_json::to_vec(&json).unwrap()).unwrap();
    load_gltf(&path)
}

pub fn invalid_field(result: Result<Scene, SceneError>) -> (String, String) {
    match result {
        Err(SceneError::Invalid {
            path,
            field,
            message,
        }) => {
            assert!(path.ends_with("edited.gltf"), "{}", path.display());
            (field, message)
        }
        other => panic!("expected SceneError::Invalid, got {other:?}"),
    }
}
