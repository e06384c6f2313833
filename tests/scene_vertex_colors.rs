//! Vertex colours into the scene model: OBJ's `v x y z r g b` (through tobj), glTF's `COLOR_0`
//! (float VEC3, normalised u8 and u16 VEC4), multiplied by the glTF material's diffuse
//! colour with colour material turned on; the TOML `color_material` table and its errors.

mod gltf_support;

use std::io::Write;

use glam::{Vec3, Vec4};
use gltf_support::glb;
use illum::scene::{ColorMaterial, ColorMaterialFace, ColorMaterialMode, load_gltf, load_scene};
use serde_json::json;

fn close4(a: Vec4, b: Vec4) -> bool {
    (a - b).abs().max_element() < 1e-6
}

#[test]
fn obj_vertex_colours_are_read_and_plain_vertices_have_none() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("tri.obj");
    std::fs::write(
        &path,
        "v 0 0 0 1 0 0\nv 1 0 0 0 0.5 0\nv 0 1 0 0 0 0.25\nf 1 2 3\n",
    )
    .unwrap();
    let shapes = illum::scene::load_obj(&path).expect("OBJ");
    let colors = shapes[0].mesh.colors.clone().expect("colours");
    assert_eq!(
        colors,
        vec![
            Vec4::new(1.0, 0.0, 0.0, 1.0),
            Vec4::new(0.0, 0.5, 0.0, 1.0),
            Vec4::new(0.0, 0.0, 0.25, 1.0)
        ]
    );
    std::fs::write(&path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    assert!(
        illum::scene::load_obj(&path).unwrap()[0]
            .mesh
            .colors
            .is_none()
    );
}

/// One triangle with `COLOR_0` of `component_type` (5126 float, 5121 u8, 5123 u16) and `kind`
/// (VEC3/VEC4) from `values` (already in that type's units), base colour (0.5, 1, 0.25, 0.8).
fn colour_glb(component_type: u32, kind: &str, values: &[f64]) -> Vec<u8> {
    let mut bin = Vec::new();
    for v in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
        bin.extend(v.to_le_bytes());
    }
    let offset = bin.len();
    for &v in values {
        match component_type {
            5126 => bin.extend((v as f32).to_le_bytes()),
            5121 => bin.push(v as u8),
            _ => bin.extend((v as u16).to_le_bytes()),
        }
    }
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let json = json!({
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "tri", "mesh": 0}],
        "materials": [{"pbrMetallicRoughness":
            {"baseColorFactor": [0.5, 1.0, 0.25, 0.8], "metallicFactor": 0.0}}],
        "meshes": [{"primitives": [
            {"attributes": {"POSITION": 0, "COLOR_0": 1}, "material": 0}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
             "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]},
            {"bufferView": 1, "componentType": component_type, "count": 3, "type": kind,
             "normalized": component_type != 5126}
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": offset, "byteLength": bin.len() - offset}
        ],
        "buffers": [{"byteLength": bin.len()}]
    });
    glb(&json, &bin)
}

fn load(bytes: &[u8]) -> illum::scene::Scene {
    let mut f = tempfile::Builder::new().suffix(".glb").tempfile().unwrap();
    f.write_all(bytes).unwrap();
    load_gltf(f.path()).expect("glTF loads")
}

#[test]
fn gltf_color_0_multiplies_the_base_colour_through_colour_material() {
    let cases: [(u32, &str, Vec<f64>, [Vec4; 3]); 3] = [
        (
            5126,
            "VEC3",
            vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.5, 0.5, 0.5],
            [
                Vec4::new(1.0, 0.0, 0.0, 1.0),
                Vec4::new(0.0, 1.0, 0.0, 1.0),
                Vec4::splat(0.5).with_w(1.0),
            ],
        ),
        (
            5121,
            "VEC4",
            vec![
                255.0, 0.0, 51.0, 255.0, 0.0, 255.0, 0.0, 102.0, 17.0, 34.0, 51.0, 0.0,
            ],
            [
                Vec4::new(1.0, 0.0, 0.2, 1.0),
                Vec4::new(0.0, 1.0, 0.0, 0.4),
                Vec4::new(17.0 / 255.0, 34.0 / 255.0, 0.2, 0.0),
            ],
        ),
        (
            5123,
            "VEC4",
            vec![
                65535.0, 0.0, 13107.0, 65535.0, 0.0, 65535.0, 0.0, 32767.0, 0.0, 0.0, 65535.0, 0.0,
            ],
            [
                Vec4::new(1.0, 0.0, 0.2, 1.0),
                Vec4::new(0.0, 1.0, 0.0, 32767.0 / 65535.0),
                Vec4::new(0.0, 0.0, 1.0, 0.0),
            ],
        ),
    ];
    for (ty, kind, values, color_0) in cases {
        let scene = load(&colour_glb(ty, kind, &values));
        assert_eq!(
            scene.settings.color_material,
            Some(ColorMaterial {
                face: ColorMaterialFace::FrontAndBack,
                mode: ColorMaterialMode::AmbientAndDiffuse,
            })
        );
        let o = &scene.objects[0];
        let m = &o.material.front;
        // glTF's base colour enters the Phong mapping linearly: K_a = K_d = base · 0.96.
        assert!(
            (m.diffuse - Vec3::new(0.5, 1.0, 0.25) * 0.96)
                .abs()
                .max_element()
                < 1e-6
        );
        assert_eq!(m.ambient, m.diffuse);
        // The default alphaMode OPAQUE ignores alpha: the base colour's 0.8 and COLOR_0's.
        assert_eq!(m.alpha, 1.0);
        let tint = m.diffuse.extend(1.0);
        let colors = o.mesh.colors.as_ref().expect("colours");
        for (got, c) in colors.iter().zip(color_0) {
            let want = (c * tint).with_w(1.0);
            assert!(close4(*got, want), "{ty} {kind}: {got} vs {want}");
        }
    }
}

#[test]
fn gltf_without_color_0_turns_nothing_on() {
    let scene = load(&gltf_support::quad_glb());
    assert!(scene.objects[0].mesh.colors.is_none());
    assert_eq!(scene.settings.color_material, None);
}

#[test]
fn toml_color_material_defaults_and_errors() {
    let dir = tempfile::tempdir().unwrap();
    let write = |render: &str| {
        let path = dir.path().join("s.toml");
        std::fs::write(
            &path,
            format!("[[object]]\nmesh = {{ kind = \"sphere\" }}\n[render]\n{render}\n"),
        )
        .unwrap();
        load_scene(&path)
    };
    let s = write("color_material = {}").expect("loads");
    assert_eq!(s.settings.color_material, Some(ColorMaterial::default()));
    assert_eq!(
        ColorMaterial::default(),
        ColorMaterial {
            face: ColorMaterialFace::FrontAndBack,
            mode: ColorMaterialMode::AmbientAndDiffuse
        }
    );
    let s = write("color_material = { face = \"back\", mode = \"specular\" }").expect("loads");
    assert_eq!(
        s.settings.color_material,
        Some(ColorMaterial {
            face: ColorMaterialFace::Back,
            mode: ColorMaterialMode::Specular
        })
    );
    assert_eq!(write("").unwrap().settings.color_material, None);
    let e = write("color_material = { mode = \"shiny\" }")
        .unwrap_err()
        .to_string();
    assert!(e.contains("s.toml") && e.contains("shiny"), "{e}");
    let e = write("color_material = { side = \"back\" }")
        .unwrap_err()
        .to_string();
    assert!(e.contains("side"), "{e}");
}

#[test]
fn a_colour_count_that_disagrees_with_the_positions_is_an_error_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.toml");
    std::fs::write(&path, "[[object]]\nmesh = { kind = \"cube\" }\n").unwrap();
    let mut scene = load_scene(&path).unwrap();
    let mut mesh = (*scene.objects[0].mesh).clone();
    mesh.colors = Some(vec![Vec4::ONE; 2]);
    scene.objects[0].mesh = std::sync::Arc::new(mesh);
    let e = illum::scene::validate(&scene, &path)
        .unwrap_err()
        .to_string();
    assert!(e.contains("objects[0].mesh.colors"), "{e}");
}
