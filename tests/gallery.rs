//! Every scene in `scenes/` loads, its values match the file's own text (read here with plain
//! `toml`, independently of the loader), and together the gallery exercises every feature.

use std::path::{Path, PathBuf};

use glam::{Vec3, Vec4};
use illum::scene::{Camera, Scene, load_scene, preset, preset_names};
use toml::{Table, Value};

fn scene_files() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
}

fn floats(v: &Value) -> Vec<f32> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| {
            x.as_float()
                .unwrap_or_else(|| x.as_integer().unwrap() as f32 as f64) as f32
        })
        .collect()
}

fn load(name: &str) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name);
    load_scene(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn every_scene_loads_and_matches_its_text() {
    let files = scene_files();
    assert!(files.len() >= 14, "gallery has {} scenes", files.len());
    for path in files {
        let scene = load_scene(&path).unwrap_or_else(|e| panic!("{e}"));
        let text: Table = toml::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let file = path.display();
        let lights = text
            .get("light")
            .and_then(Value::as_array)
            .cloned()
            .unwrap_or_default();
        assert_eq!(scene.lights.len(), lights.len(), "{file}");
        for (l, t) in scene.lights.iter().zip(&lights) {
            if let Some(p) = t.get("position") {
                assert_eq!(l.position, Vec4::from_slice(&floats(p)), "{file}");
            }
            if let Some(d) = t.get("diffuse") {
                assert_eq!(l.diffuse, Vec3::from_slice(&floats(d)), "{file}");
            }
        }
        if let Some(render) = text.get("render") {
            if let Some(w) = render.get("width") {
                assert_eq!(
                    scene.settings.width as i64,
                    w.as_integer().unwrap(),
                    "{file}"
                );
            }
            if let Some(h) = render.get("height") {
                assert_eq!(
                    scene.settings.height as i64,
                    h.as_integer().unwrap(),
                    "{file}"
                );
            }
        }
        if let (Some(eye), Camera::LookAt { eye: e, .. }) =
            (text.get("camera").and_then(|c| c.get("eye")), &scene.camera)
        {
            assert_eq!(*e, Vec3::from_slice(&floats(eye)), "{file}");
        }
        let objects = text
            .get("object")
            .and_then(Value::as_array)
            .cloned()
            .unwrap_or_default();
        let builtin: Vec<&Value> = objects
            .iter()
            .filter(|o| o["mesh"]["kind"].as_str() != Some("obj"))
            .collect();
        if builtin.len() == objects.len() {
            assert_eq!(scene.objects.len(), objects.len(), "{file}");
            for (o, t) in scene.objects.iter().zip(&objects) {
                if let Some(name) = t.get("name") {
                    assert_eq!(o.name, name.as_str().unwrap(), "{file}");
                }
                let materials = text.get("materials").and_then(Value::as_table);
                if let Some(name) = t.get("material").and_then(Value::as_str)
                    && !materials.is_some_and(|m| m.contains_key(name))
                {
                    assert_eq!(o.material.front, preset(name).unwrap(), "{file}: {name}");
                }
            }
        }
    }
}

#[test]
fn shininess_sweep_is_the_notes_sweep() {
    let s = load("shininess-sweep.toml");
    let n: Vec<f32> = s
        .objects
        .iter()
        .map(|o| o.material.front.shininess)
        .collect();
    assert_eq!(n, [10.0, 30.0, 90.0, 270.0]);
}

#[test]
fn directional_and_point_differ_only_in_the_light() {
    let (d, p) = (load("directional.toml"), load("point.toml"));
    assert!(d.lights[0].is_directional() && !p.lights[0].is_directional());
    assert_eq!(d.objects, p.objects);
    assert_eq!(d.camera, p.camera);
}

#[test]
fn spotlight_on_a_fine_plane() {
    let s = load("spotlight.toml");
    // shared/refs/gl/e_spotlight: cutoff 30, exponent 8, 128x128 cells of two triangles.
    assert!(s.lights[0].is_spot());
    assert_eq!(
        (s.lights[0].spot.cutoff_deg, s.lights[0].spot.exponent),
        (30.0, 8.0)
    );
    assert_eq!(s.objects[0].mesh.triangle_count(), 2 * 128 * 128);
    // The floor faces up.
    assert!(s.objects[0].mesh.normals.iter().all(|n| *n == Vec3::Y));
}

#[test]
fn cornell_boxes_take_their_materials_from_the_mtl() {
    let s = load("cbox-area.toml");
    assert_eq!(s.objects.len(), 8);
    let light = s.objects.iter().find(|o| o.name == "cbox/light").unwrap();
    assert_eq!(light.material.front.emission, Vec3::new(17.0, 12.0, 4.0));
    assert!(s.lights.is_empty());
    let p = load("cbox-point.toml");
    assert_eq!(p.objects.len(), 7);
    assert!(p.objects.iter().all(|o| !o.material.front.has_emission()));
    assert_eq!(p.lights[0].attenuation.quadratic, 1.0);
}

#[test]
fn material_gallery_has_every_preset() {
    let s = load("material-gallery.toml");
    let names: Vec<&str> = s.objects.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, preset_names().collect::<Vec<_>>());
}

#[test]
fn the_gallery_exercises_every_feature() {
    let all: Vec<_> = scene_files()
        .iter()
        .map(|p| load_scene(p).unwrap().features())
        .collect();
    let any = |f: &dyn Fn(&illum::scene::SceneFeatures) -> bool| all.iter().any(f);
    assert!(any(&|f| f.directional_lights > 0));
    assert!(any(&|f| f.point_lights > 0));
    assert!(any(&|f| f.spot_lights > 0));
    assert!(any(&|f| f.eye_space_lights > 0));
    assert!(any(&|f| f.attenuation));
    assert!(any(&|f| f.emission));
    assert!(any(&|f| f.two_sided));
    assert!(any(&|f| f.local_viewer));
    assert!(any(&|f| f.phong_specular));
    assert!(any(&|f| f.flat && f.gouraud && f.phong_shading));
    assert!(any(&|f| f.light_count >= 3));
    assert!(any(&|f| f.global_ambient));
    let camera_matrices = scene_files()
        .iter()
        .any(|p| matches!(load_scene(p).unwrap().camera, Camera::Matrices { .. }));
    assert!(camera_matrices);
}

/// Every object but the floors lies wholly inside the view volume (NDC x, y, z in [-1, 1]), so
/// no gallery scene crops what it shows or loses it to the near/far planes.
#[test]
fn every_camera_sees_its_objects() {
    for path in scene_files() {
        let s = load_scene(&path).unwrap();
        let clip = s.camera.projection(s.settings.aspect()) * s.camera.view();
        for o in s.objects.iter().filter(|o| o.name != "floor") {
            for &p in &o.mesh.positions {
                let c = clip * o.transform.transform_point3(p).extend(1.0);
                let ndc = c.truncate() / c.w;
                assert!(
                    c.w > 0.0 && ndc.abs().max_element() <= 1.0,
                    "{}: `{}` vertex {p} is outside the view (NDC {ndc})",
                    path.display(),
                    o.name
                );
            }
        }
    }
}
