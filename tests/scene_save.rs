//! Saving a scene as TOML: every scene of the gallery, the built-in scene, an OBJ and a glTF
//! scene load back from the saved file to an equal `Scene`, every `f32` bit for bit.

use std::path::{Path, PathBuf};

use glam::{Vec3, Vec4};
use illum::scene::{
    Scene, SpotFalloff, default_scene, load_scene, parse_scene, save_scene, scene_to_toml,
};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Saves `scene` into a fresh folder (not the scene's own, so paths must survive the move)
/// and loads it back.
fn round_trip(scene: &Scene) -> Scene {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("saved.toml");
    save_scene(scene, &path).unwrap_or_else(|e| panic!("{}: {e}", scene.name));
    load_scene(&path).unwrap_or_else(|e| panic!("{}: {e}", scene.name))
}

fn assert_round_trips(scene: &Scene) {
    let back = round_trip(scene);
    // Field by field first, so that a failure names what differs.
    assert_eq!(back.camera, scene.camera, "{}: camera", scene.name);
    assert_eq!(back.lights, scene.lights, "{}: lights", scene.name);
    assert_eq!(back.light_model, scene.light_model, "{}", scene.name);
    assert_eq!(back.settings, scene.settings, "{}: settings", scene.name);
    assert_eq!(back.objects.len(), scene.objects.len(), "{}", scene.name);
    for (b, o) in back.objects.iter().zip(&scene.objects) {
        assert_eq!(b.name, o.name);
        assert_eq!(b.material, o.material, "{}: {}", scene.name, o.name);
        assert_eq!(b.transform, o.transform, "{}: {}", scene.name, o.name);
        assert_eq!(b.mesh, o.mesh, "{}: {}", scene.name, o.name);
    }
    assert_eq!(&back, scene);
}

#[test]
fn every_gallery_scene_round_trips() {
    let mut count = 0;
    for entry in std::fs::read_dir(root().join("scenes")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            // Loaded by an absolute path, as the saved file names its textures.
            assert_round_trips(&load_scene(&path).unwrap());
            count += 1;
        }
    }
    assert!(count >= 10, "only {count} scenes found");
}

#[test]
fn built_in_obj_and_gltf_scenes_round_trip() {
    assert_round_trips(&default_scene());
    assert_round_trips(&load_scene(root().join("scenes/cbox/cbox_area.obj")).unwrap());
    assert_round_trips(&load_scene(root().join("tests/data/gltf/lights_camera.gltf")).unwrap());
}

#[test]
fn awkward_floats_and_every_light_kind_round_trip() {
    let mut scene = default_scene();
    let third = 1.0f32 / 3.0;
    let l = &mut scene.lights[0];
    // Shortest forms that a naive `{:.6}` would lose, the largest finite f32, a subnormal.
    l.diffuse = Vec3::new(third, 0.1 + f32::EPSILON, f32::MAX);
    l.ambient = Vec3::new(1e-40, 16_777_215.0, 0.3);
    l.position = Vec4::new(-1e-30, 2.5e30, 1.0 / 7.0, 1.0);
    l.spot.cutoff_deg = 33.333_332;
    l.spot.falloff = SpotFalloff::Smooth { inner_deg: third };
    l.spot.exponent = 0.0;
    l.name = Some("a \"quoted\" name\nwith a newline".into());
    let mut off = scene.lights[0].clone();
    off.enabled = false;
    off.spot.falloff = SpotFalloff::Exponent;
    off.spot.exponent = 270.0;
    scene.lights.push(off);
    scene.objects[1].material.front.shininess = 0.1;
    scene.objects[1].material.back.diffuse = Vec3::splat(third);
    scene.light_model.two_sided = true;
    scene.settings.time_budget_s = Some(0.1);
    scene.settings.target_error = Some(1.0 / 3.0);
    scene.settings.cull_face = Some(illum::scene::CullFace::Back);
    illum::scene::validate(&scene, Path::new("edited")).unwrap();
    assert_round_trips(&scene);
}

#[test]
fn the_saved_text_is_a_scene_file_without_defaults_to_rely_on() {
    let scene = default_scene();
    let text = scene_to_toml(&scene, Path::new("out.toml")).unwrap();
    // Every light key is written, so the `[[light]]`'s position in the file does not matter.
    assert!(text.contains("diffuse = ["), "{text}");
    assert!(text.contains("kind = \"triangles\""));
    let back = parse_scene(&text, Path::new("elsewhere/out.toml")).unwrap();
    assert_eq!(back, scene);
}

#[test]
fn a_missing_folder_is_an_error_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("no/such/folder/saved.toml");
    let err = save_scene(&default_scene(), &path).unwrap_err().to_string();
    assert!(err.contains("does not exist"), "{err}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}
