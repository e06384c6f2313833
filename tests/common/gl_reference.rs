//! Loads the OpenGL reference scenes (`tests/data/gl/<name>/scene.json`, from
//! `shared/refs/gl`) into illum's [`Scene`], with the exact matrices GL used, and their PNGs.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Mat4, Vec3, Vec4};
use illum::image::Image;
use illum::scene::texture::MaterialTextures;
use illum::scene::{
    Attenuation, Camera, ColorControl, CullFace, FacedMaterial, FlatSource, FrontFace, Light,
    LightModel, LightSpace, Material, Mesh, Object, Scene, Shading, Spot,
};
use serde_json::Value;

pub const SCENES: [&str; 4] = [
    "a_brass",
    "e_spotlight",
    "i_two_side_on",
    "k_flat_last_vertex",
];

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/gl")
}

fn floats(v: &Value) -> Vec<f32> {
    v.as_array()
        .unwrap_or_else(|| panic!("expected an array, got {v}"))
        .iter()
        .map(|x| x.as_f64().expect("number") as f32)
        .collect()
}

fn vec3(v: &Value) -> Vec3 {
    Vec3::from_slice(&floats(v)[..3])
}

fn vec4(v: &Value) -> Vec4 {
    Vec4::from_slice(&floats(v)[..4])
}

fn mat4(v: &Value) -> Mat4 {
    Mat4::from_cols_slice(&floats(v))
}

/// The references' OBJ subset: `v x y z`, `vn x y z`, `f a//a b//b c//c` (vertex = normal index).
pub fn read_obj(path: &Path) -> Mesh {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut mesh = Mesh::default();
    let parse = |s: &str| s.parse::<f32>().expect("OBJ number");
    for line in text.lines() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => mesh.positions.push(Vec3::new(
                parse(it.next().unwrap()),
                parse(it.next().unwrap()),
                parse(it.next().unwrap()),
            )),
            Some("vn") => mesh.normals.push(Vec3::new(
                parse(it.next().unwrap()),
                parse(it.next().unwrap()),
                parse(it.next().unwrap()),
            )),
            Some("f") => {
                let idx: Vec<u32> = it
                    .map(|c| c.split("//").next().unwrap().parse::<u32>().unwrap() - 1)
                    .collect();
                assert_eq!(idx.len(), 3, "triangles only");
                mesh.indices.push([idx[0], idx[1], idx[2]]);
            }
            _ => {}
        }
    }
    assert_eq!(mesh.positions.len(), mesh.normals.len());
    mesh
}

fn material(v: &Value) -> Material {
    Material {
        ambient: vec3(&v["ambient"]),
        diffuse: vec3(&v["diffuse"]),
        specular: vec3(&v["specular"]),
        emission: vec3(&v["emission"]),
        shininess: v["shininess"].as_f64().unwrap() as f32,
        alpha: floats(&v["diffuse"])[3],
        ..Default::default()
    }
}

/// The reference scene `name` as an illum scene.
pub fn load(name: &str) -> Scene {
    load_in(&root(), name)
}

/// The reference scene `name` of the reference folder `root` (its meshes relative to `root`),
/// with the GL state of tests/data/gl-state (culling, normals, the alpha test, the colour
/// control) where the file records it.
pub fn load_in(root: &Path, name: &str) -> Scene {
    let dir = root.join(name);
    let text = std::fs::read_to_string(dir.join("scene.json")).expect("scene.json");
    let j: Value = serde_json::from_str(&text).expect("valid JSON");
    let cam = &j["camera"];
    let lights = j["lights"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| {
            let eye = l["given_in"] == "eye";
            let (pos, dir) = if eye {
                ("position_eye", "spot_direction_eye")
            } else {
                ("position_world", "spot_direction_world")
            };
            let a = floats(&l["attenuation"]);
            Light {
                name: l["gl_light"].as_str().map(String::from),
                enabled: true,
                ambient: vec3(&l["ambient"]),
                diffuse: vec3(&l["diffuse"]),
                specular: vec3(&l["specular"]),
                position: vec4(&l[pos]),
                space: if eye {
                    LightSpace::Eye
                } else {
                    LightSpace::World
                },
                attenuation: Attenuation {
                    constant: a[0],
                    linear: a[1],
                    quadratic: a[2],
                },
                spot: Spot {
                    direction: vec3(&l[dir]),
                    cutoff_deg: l["spot_cutoff_deg"].as_f64().unwrap() as f32,
                    exponent: l["spot_exponent"].as_f64().unwrap() as f32,
                    ..Spot::default()
                },
            }
        })
        .collect();
    let lm = &j["light_model"];
    let objects = j["objects"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| Object {
            name: o["name"].as_str().unwrap().into(),
            mesh: Arc::new(read_obj(&root.join(o["mesh"].as_str().unwrap()))),
            material: FacedMaterial {
                front: material(&o["material"]["front"]),
                back: material(&o["material"]["back"]),
            },
            transform: mat4(&o["model_matrix_colmajor"]),
            shading: None,
        })
        .collect();
    let mut scene = Scene {
        name: name.into(),
        camera: Camera::Matrices {
            view: mat4(&cam["view_matrix_colmajor"]),
            projection: mat4(&cam["projection_matrix_colmajor"]),
        },
        lights,
        light_model: LightModel {
            ambient: vec3(&lm["ambient"]),
            local_viewer: lm["local_viewer"].as_bool().unwrap(),
            two_sided: lm["two_side"].as_bool().unwrap(),
            ..LightModel::default()
        },
        objects,
        ..Scene::default()
    };
    let img = &j["image"];
    scene.settings.width = img["width"].as_u64().unwrap() as u32;
    scene.settings.height = img["height"].as_u64().unwrap() as u32;
    scene.settings.background = vec4(&img["background_rgba"]);
    scene.settings.shading = match j["shade_model"].as_str().unwrap() {
        "FLAT" => Shading::Flat,
        _ => Shading::Gouraud,
    };
    scene.settings.flat_source = match j["provoking_vertex"].as_str().unwrap() {
        "FIRST" => FlatSource::FirstVertex,
        _ => FlatSource::LastVertex,
    };
    scene.settings.cull_face = match j["cull_face"].as_str() {
        Some("BACK") => Some(CullFace::Back),
        Some("FRONT") => Some(CullFace::Front),
        Some("FRONT_AND_BACK") => Some(CullFace::FrontAndBack),
        _ => None,
    };
    if j["front_face"] == "CW" {
        scene.settings.front_face = FrontFace::Cw;
    }
    if lm["color_control"] == "GL_SEPARATE_SPECULAR_COLOR" {
        scene.light_model.color_control = ColorControl::SeparateSpecularColor;
    }
    // glAlphaFunc(GL_GEQUAL, ref) is illum's `alpha_cutoff` (held by the front material).
    if let Some(cutoff) = j["alpha_test"]["ref"].as_f64() {
        assert_eq!(j["alpha_test"]["func"], "GL_GEQUAL");
        for o in &mut scene.objects {
            o.material.front.textures = Some(Arc::new(MaterialTextures {
                alpha_cutoff: Some(cutoff as f32),
                ..MaterialTextures::default()
            }));
        }
    }
    scene.settings.normalize = j["normalize"].as_bool().unwrap_or(true);
    scene.settings.rescale_normal = j["rescale_normal"].as_bool().unwrap_or(false);
    scene
}

/// A reference PNG (`render_rgb16.png` or `render_rgb8.png`) as a linear image.
pub fn reference_image(name: &str, file: &str) -> Image {
    reference_image_in(&root(), name, file)
}

/// A reference PNG of the reference folder `root`.
pub fn reference_image_in(root: &Path, name: &str, file: &str) -> Image {
    let img = image::open(root.join(name).join(file)).expect("reference PNG");
    let rgb = img.to_rgb32f();
    let mut out = Image::new(rgb.width(), rgb.height(), Vec4::ONE);
    for (x, y, p) in rgb.enumerate_pixels() {
        out.set(x, y, Vec4::new(p[0], p[1], p[2], 1.0));
    }
    out
}
