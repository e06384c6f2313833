//! The gallery scenes that reproduce the OpenGL references load into the numbers those
//! references were drawn with (tests/data/gl/*/scene.json, from shared/refs/gl): camera and
//! its matrices, lights, light model, materials, model matrices, mesh sizes and shading.

use std::path::Path;

use glam::{Mat4, Vec3, Vec4};
use illum::scene::{Camera, FlatSource, LightSpace, Scene, Shading, load_scene};
use serde_json::Value;

fn f32s(v: &Value) -> Vec<f32> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap() as f32)
        .collect()
}

fn rgb(v: &Value) -> Vec3 {
    Vec3::from_slice(&f32s(v)[..3])
}

fn mat(v: &Value) -> Mat4 {
    Mat4::from_cols_slice(&f32s(v))
}

fn assert_mat_close(a: Mat4, b: Mat4, what: &str) {
    let d = (a - b)
        .to_cols_array()
        .iter()
        .fold(0f32, |m, x| m.max(x.abs()));
    assert!(d < 2e-6, "{what}: {a} vs {b} (max difference {d})");
}

fn check(scene_file: &str, reference: &str) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let s: Scene = load_scene(root.join("scenes").join(scene_file)).unwrap();
    let text = std::fs::read_to_string(
        root.join("tests/data/gl")
            .join(reference)
            .join("scene.json"),
    )
    .unwrap();
    let r: Value = serde_json::from_str(&text).unwrap();
    let what = |k: &str| format!("{scene_file} vs {reference}: {k}");

    let image = &r["image"];
    assert_eq!(s.settings.width as u64, image["width"].as_u64().unwrap());
    assert_eq!(s.settings.height as u64, image["height"].as_u64().unwrap());
    assert_eq!(
        s.settings.background,
        Vec4::from_slice(&f32s(&image["background_rgba"]))
    );

    let cam = &r["camera"];
    if let Camera::LookAt {
        eye,
        target,
        up,
        fovy_deg,
        near,
        far,
    } = s.camera
    {
        assert_eq!(eye, rgb(&cam["eye"]), "{}", what("eye"));
        assert_eq!(target, rgb(&cam["center"]), "{}", what("center"));
        assert_eq!(up, rgb(&cam["up"]), "{}", what("up"));
        assert_eq!(fovy_deg as f64, cam["fovy_deg"].as_f64().unwrap());
        assert_eq!(
            (near as f64, far as f64),
            (cam["near"].as_f64().unwrap(), cam["far"].as_f64().unwrap())
        );
    }
    // Whichever way the camera is given, it must produce the matrices GL read back.
    assert_mat_close(
        s.camera.view(),
        mat(&cam["view_matrix_colmajor"]),
        &what("view matrix"),
    );
    assert_mat_close(
        s.camera.projection(s.settings.aspect()),
        mat(&cam["projection_matrix_colmajor"]),
        &what("projection matrix"),
    );

    let lm = &r["light_model"];
    assert_eq!(s.light_model.ambient, rgb(&lm["ambient"]));
    assert_eq!(
        s.light_model.local_viewer,
        lm["local_viewer"].as_bool().unwrap()
    );
    assert_eq!(s.light_model.two_sided, lm["two_side"].as_bool().unwrap());

    let lights = r["lights"].as_array().unwrap();
    assert_eq!(s.lights.len(), lights.len());
    for (l, g) in s.lights.iter().zip(lights) {
        let space = match g["given_in"].as_str().unwrap() {
            "world" => LightSpace::World,
            _ => LightSpace::Eye,
        };
        assert_eq!(l.space, space);
        assert_eq!(
            l.position,
            Vec4::from_slice(&f32s(&g["position_given"])),
            "{}",
            what("light position")
        );
        assert_eq!(l.ambient, rgb(&g["ambient"]));
        assert_eq!(l.diffuse, rgb(&g["diffuse"]));
        assert_eq!(l.specular, rgb(&g["specular"]));
        assert_eq!(l.spot.direction, rgb(&g["spot_direction_given"]));
        assert_eq!(
            l.spot.cutoff_deg as f64,
            g["spot_cutoff_deg"].as_f64().unwrap()
        );
        assert_eq!(l.spot.exponent as f64, g["spot_exponent"].as_f64().unwrap());
        let a = l.attenuation;
        assert_eq!(
            vec![a.constant, a.linear, a.quadratic],
            f32s(&g["attenuation"])
        );
    }

    let shading = match r["shade_model"].as_str().unwrap() {
        "FLAT" => Shading::Flat,
        _ => Shading::Gouraud,
    };
    assert_eq!(r["provoking_vertex"].as_str(), Some("LAST"));
    assert_eq!(s.settings.flat_source, FlatSource::LastVertex);

    let objects = r["objects"].as_array().unwrap();
    assert_eq!(s.objects.len(), objects.len());
    for (o, g) in s.objects.iter().zip(objects) {
        assert_eq!(
            o.shading.unwrap_or(s.settings.shading),
            shading,
            "{}",
            what("shading")
        );
        assert_mat_close(
            o.transform,
            mat(&g["model_matrix_colmajor"]),
            &what("model matrix"),
        );
        let info = &g["mesh_info"];
        assert_eq!(
            o.mesh.positions.len() as u64,
            info["vertices"].as_u64().unwrap(),
            "{}",
            what("vertices")
        );
        assert_eq!(
            o.mesh.triangle_count() as u64,
            info["triangles"].as_u64().unwrap(),
            "{}",
            what("triangles")
        );
        for (m, face) in [(&o.material.front, "front"), (&o.material.back, "back")] {
            let gm = &g["material"][face];
            assert_eq!(m.ambient, rgb(&gm["ambient"]), "{}", what(face));
            assert_eq!(m.diffuse, rgb(&gm["diffuse"]), "{}", what(face));
            assert_eq!(m.specular, rgb(&gm["specular"]), "{}", what(face));
            assert_eq!(m.emission, rgb(&gm["emission"]), "{}", what(face));
            assert_eq!(
                m.shininess as f64,
                gm["shininess"].as_f64().unwrap() as f32 as f64,
                "{}",
                what(face)
            );
        }
    }
}

#[test]
fn brass_by_matrices_is_a_brass() {
    check("gl-brass-matrices.toml", "a_brass");
}

#[test]
fn spotlight_is_e_spotlight() {
    check("spotlight.toml", "e_spotlight");
}

#[test]
fn two_sided_is_i_two_side_on() {
    check("two-sided.toml", "i_two_side_on");
}

#[test]
fn flat_last_vertex_is_k_flat_last_vertex() {
    check("gl-flat-last-vertex.toml", "k_flat_last_vertex");
}
