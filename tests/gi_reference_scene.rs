//! `scenes/cbox-area.toml` loads into the numbers of the Mitsuba 3 Cornell box reference
//! (tests/data/cbox-area/scene.json, from shared/refs/gi): camera, film, each object's
//! albedo and emitted radiance, the emitter's quad, and the path depth.

use std::path::Path;

use glam::Vec3;
use illum::scene::{Camera, load_scene};
use serde_json::Value;

fn vec3(v: &Value) -> Vec3 {
    let a: Vec<f32> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap() as f32)
        .collect();
    Vec3::from_slice(&a)
}

#[test]
fn cbox_area_is_the_mitsuba_reference() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let s = load_scene(root.join("scenes/cbox-area.toml")).unwrap();
    let text = std::fs::read_to_string(root.join("tests/data/cbox-area/scene.json")).unwrap();
    let r: Value = serde_json::from_str(&text).unwrap();

    let cam = &r["camera"];
    let Camera::LookAt {
        eye,
        target,
        up,
        fovy_deg,
        near,
        ..
    } = s.camera
    else {
        panic!("cbox-area.toml uses a look-at camera");
    };
    assert_eq!(eye, vec3(&cam["eye"]));
    assert_eq!(target, vec3(&cam["target"]));
    assert_eq!(up, vec3(&cam["up"]));
    assert_eq!(fovy_deg, cam["vfov_deg"].as_f64().unwrap() as f32);
    assert_eq!(near, cam["near_clip"].as_f64().unwrap() as f32);
    assert_eq!(
        s.settings.width as u64,
        r["film"]["width"].as_u64().unwrap()
    );
    assert_eq!(
        s.settings.height as u64,
        r["film"]["height"].as_u64().unwrap()
    );
    assert_eq!(
        s.settings.max_depth as u64,
        r["integrator"]["mitsuba_max_depth"].as_u64().unwrap()
    );

    let objects = r["objects"].as_array().unwrap();
    assert_eq!(s.objects.len(), objects.len());
    for g in objects {
        let name = format!("cbox/{}", g["name"].as_str().unwrap());
        let o = s
            .objects
            .iter()
            .find(|o| o.name == name)
            .unwrap_or_else(|| panic!("{name}"));
        let m = &o.material.front;
        assert_eq!(m.diffuse, vec3(&g["albedo_rgb"]), "{name} albedo");
        assert_eq!(
            m.emission,
            vec3(&g["emission_radiance_rgb"]),
            "{name} emission"
        );
        assert_eq!(m.specular, Vec3::ZERO, "{name}: Lambertian");
    }
    // The emitter: its quad's corners and its downward front face.
    let light = &r["lights"][0];
    let quad = s.objects.iter().find(|o| o.name == "cbox/light").unwrap();
    for (p, corner) in quad
        .mesh
        .positions
        .iter()
        .zip(light["quad_corners"].as_array().unwrap())
    {
        assert_eq!(*p, vec3(corner));
    }
    let area: f32 = (0..quad.mesh.triangle_count())
        .map(|t| quad.mesh.face_normal(t).length() / 2.0)
        .sum();
    assert!((area - light["area"].as_f64().unwrap() as f32).abs() < 1e-6);
    assert!(quad.mesh.face_normal(0).normalize().dot(Vec3::NEG_Y) > 0.999999);
    // No lights besides the quad, no global ambient: the local model sees emission only.
    assert!(s.lights.is_empty());
    assert_eq!(s.light_model.ambient, Vec3::ZERO);
}
