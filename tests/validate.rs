//! Every validation error, one test each: the message names the file and the field.

use std::path::Path;
use std::sync::Arc;

use glam::{Mat4, Vec3};
use illum::scene::{Camera, Mesh, Scene, SceneError, default_scene, parse_scene, validate};

const FILE: &str = "gallery/bad.toml";

/// A scene with a camera, one light and one sphere; each argument adds keys to its table.
fn scene_text(camera: &str, light: &str, object: &str, rest: &str) -> String {
    let position = if light.contains("position") {
        ""
    } else {
        "position = [1, 1, 1, 1]"
    };
    format!(
        "[camera]\neye = [0, 0, 5]\n{camera}\n\
         [[light]]\n{position}\n{light}\n\
         [[object]]\nmesh = {{ kind = \"sphere\", stacks = 4, slices = 6 }}\n{object}\n{rest}"
    )
}

/// Parses `text` and expects a validation error on `field` whose message contains `needle`.
fn expect_invalid(text: &str, field: &str, needle: &str) {
    let err = parse_scene(text, Path::new(FILE)).expect_err("scene should be rejected");
    let message = err.to_string();
    match &err {
        SceneError::Invalid { path, field: f, .. } => {
            assert_eq!(path, Path::new(FILE));
            assert_eq!(f, field, "wrong field in: {message}");
        }
        other => panic!("expected an Invalid error, got {other:?}"),
    }
    assert!(message.contains(FILE), "file missing in: {message}");
    assert!(
        message.contains(&format!("`{field}`")),
        "field missing in: {message}"
    );
    assert!(message.contains(needle), "`{needle}` missing in: {message}");
}

fn bad_camera(keys: &str, field: &str, needle: &str) {
    expect_invalid(&scene_text(keys, "", "", ""), field, needle);
}
fn bad_light(keys: &str, field: &str, needle: &str) {
    expect_invalid(&scene_text("", keys, "", ""), field, needle);
}
fn bad_object(keys: &str, field: &str, needle: &str) {
    expect_invalid(&scene_text("", "", keys, ""), field, needle);
}
fn bad_rest(keys: &str, field: &str, needle: &str) {
    expect_invalid(&scene_text("", "", "", keys), field, needle);
}

#[test]
fn the_base_scene_is_valid() {
    parse_scene(&scene_text("", "", "", ""), Path::new(FILE)).unwrap();
}

#[test]
fn non_finite_numbers() {
    bad_object(
        "material = { diffuse = [nan, 0, 0] }",
        "objects[0].material.diffuse",
        "finite",
    );
    bad_camera("target = [inf, 0, 0]", "camera.target", "finite");
    bad_light("spot_exponent = nan", "lights[0].spot_exponent", "finite");
    bad_object("translate = [0, -inf, 0]", "objects[0].transform", "finite");
    bad_light("position = [0, nan, 0, 1]", "lights[0].position", "finite");
}

#[test]
fn negative_colours() {
    bad_light("ambient = [-0.1, 0, 0]", "lights[0].ambient", "negative");
    bad_object(
        "material = { emission = [0, -1, 0] }",
        "objects[0].material.emission",
        "negative",
    );
    bad_object(
        "back_material = { specular = [0, 0, -2] }",
        "objects[0].back_material.specular",
        "negative",
    );
    bad_rest(
        "[light_model]\nambient = [-0.2, 0.2, 0.2]",
        "light_model.ambient",
        "negative",
    );
    bad_rest(
        "[render]\nbackground = [0, -1, 0]",
        "render.background",
        "negative",
    );
}

#[test]
fn negative_attenuation() {
    bad_light(
        "attenuation = [1, -0.5, 0]",
        "lights[0].attenuation",
        "negative",
    );
}

#[test]
fn all_zero_attenuation() {
    bad_light(
        "attenuation = [0, 0, 0]",
        "lights[0].attenuation",
        "(0, 0, 0)",
    );
}

#[test]
fn spot_cutoff_outside_0_90_or_180() {
    for c in ["90.5", "179", "-1", "181"] {
        bad_light(
            &format!("spot_cutoff = {c}"),
            "lights[0].spot_cutoff",
            "[0, 90]",
        );
    }
    for ok in ["0", "45", "90", "180"] {
        parse_scene(
            &scene_text("", &format!("spot_cutoff = {ok}"), "", ""),
            Path::new(FILE),
        )
        .unwrap();
    }
}

#[test]
fn negative_shininess_and_exponent() {
    bad_object(
        "material = { shininess = -1 }",
        "objects[0].material.shininess",
        "negative",
    );
    bad_light("spot_exponent = -3", "lights[0].spot_exponent", "negative");
    // Above OpenGL's 128 is accepted (the notes use n = 270).
    parse_scene(
        &scene_text(
            "",
            "spot_exponent = 200",
            "material = { shininess = 270 }",
            "",
        ),
        Path::new(FILE),
    )
    .unwrap();
}

#[test]
fn alpha_outside_0_1() {
    bad_object(
        "material = { alpha = 1.5 }",
        "objects[0].material.alpha",
        "[0, 1]",
    );
}

#[test]
fn zero_length_directions() {
    bad_light(
        "spot_direction = [0, 0, 0]",
        "lights[0].spot_direction",
        "zero-length",
    );
    bad_camera("up = [0, 0, 0]", "camera.up", "zero-length");
    bad_light(
        "position = [0, 0, 0, 0]",
        "lights[0].position",
        "non-zero direction",
    );
}

#[test]
fn directions_too_long_to_normalise() {
    bad_camera("up = [3e38, 3e38, 0]", "camera.up", "too long");
    expect_invalid(
        "[camera]\neye = [-3e38, 0, 0]\ntarget = [3e38, 0, 0]\n",
        "camera.target",
        "too far",
    );
}

#[test]
fn up_parallel_to_view() {
    bad_camera("up = [0, 0, -3]", "camera.up", "parallel");
}

#[test]
fn eye_equals_target() {
    bad_camera("target = [0, 0, 5]", "camera.target", "same point");
}

#[test]
fn near_and_far() {
    bad_camera("near = 0", "camera.near", "> 0");
    bad_camera("near = -1", "camera.near", "> 0");
    bad_camera("near = 2\nfar = 2", "camera.far", "> near");
}

#[test]
fn field_of_view() {
    bad_camera("fovy = 0", "camera.fovy", "(0, 180)");
    bad_camera("fovy = 180", "camera.fovy", "(0, 180)");
}

#[test]
fn singular_matrices() {
    let zeros = vec!["0"; 16].join(", ");
    let id = "1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1";
    expect_invalid(
        &format!("[camera]\nview = [{zeros}]\nprojection = [{id}]\n"),
        "camera.view",
        "singular",
    );
    bad_object("scale = [1, 0, 1]", "objects[0].transform", "singular");
}

#[test]
fn image_size() {
    bad_rest("[render]\nwidth = 0", "render.width", "1..=16384");
    bad_rest("[render]\nheight = 16385", "render.height", "1..=16384");
    bad_rest(
        "[render]\nwidth = 16384\nheight = 8192",
        "render.height",
        "pixels",
    );
}

#[test]
fn renderer_settings() {
    bad_rest("[render]\nspp = 0", "render.spp", "at least 1");
    bad_rest("[render]\nmax_depth = 0", "render.max_depth", "at least 1");
    bad_rest("[render]\ntime_budget = -1.0", "render.time_budget", "> 0");
    bad_rest("[render]\ntarget_error = 0.0", "render.target_error", "> 0");
}

/// Mesh errors cannot be written in TOML (built-in meshes are correct by construction); they
/// come from OBJ and glTF files, so they are checked on the loaded model.
fn expect_mesh_invalid(edit: impl FnOnce(&mut Mesh), field: &str, needle: &str) {
    let mut scene: Scene = default_scene();
    let mut mesh = (*scene.objects[1].mesh).clone();
    edit(&mut mesh);
    scene.objects[1].mesh = Arc::new(mesh);
    let err = validate(&scene, Path::new("meshes/bad.obj")).expect_err("mesh should be rejected");
    let message = err.to_string();
    assert!(
        matches!(&err, SceneError::Invalid { field: f, .. } if f == field),
        "{message}"
    );
    assert!(
        message.contains("meshes/bad.obj") && message.contains(field),
        "{message}"
    );
    assert!(
        message.contains(needle) && message.contains("object `brass`"),
        "{message}"
    );
}

#[test]
fn index_out_of_range() {
    expect_mesh_invalid(
        |m| m.indices[5][1] = 99_999,
        "objects[1].mesh.indices[5]",
        "out of range",
    );
}

#[test]
fn empty_mesh() {
    expect_mesh_invalid(|m| m.indices.clear(), "objects[1].mesh", "empty");
    expect_mesh_invalid(|m| *m = Mesh::default(), "objects[1].mesh", "empty");
}

#[test]
fn zero_length_normal() {
    expect_mesh_invalid(
        |m| m.normals[17] = Vec3::ZERO,
        "objects[1].mesh.normals[17]",
        "zero-length",
    );
}

#[test]
fn non_finite_vertex() {
    expect_mesh_invalid(
        |m| m.positions[3].y = f32::NAN,
        "objects[1].mesh.positions[3]",
        "finite",
    );
}

#[test]
fn normal_and_uv_counts() {
    expect_mesh_invalid(
        |m| {
            m.normals.pop();
        },
        "objects[1].mesh.normals",
        "normals for",
    );
    expect_mesh_invalid(|m| m.uvs = Some(vec![]), "objects[1].mesh.uvs", "UVs for");
}

#[test]
fn explicit_camera_and_transform_checked_on_the_model() {
    let mut scene = default_scene();
    scene.camera = Camera::Matrices {
        view: Mat4::IDENTITY,
        projection: Mat4::ZERO,
    };
    let err = validate(&scene, Path::new("x.gltf")).unwrap_err();
    assert!(err.to_string().contains("`camera.projection`"), "{err}");
}

#[test]
fn gltf_spot_falloff_needs_a_cone_an_inner_angle_inside_it_and_no_exponent() {
    bad_light(
        "spot_falloff = \"gltf\"",
        "lights[0].spot_cutoff",
        "needs a cone",
    );
    bad_light(
        "spot_falloff = \"gltf\"\nspot_cutoff = 30\nspot_inner_cutoff = 30",
        "lights[0].spot_inner_cutoff",
        "outside [0, cutoff 30°)",
    );
    bad_light(
        "spot_falloff = \"gltf\"\nspot_cutoff = 30\nspot_inner_cutoff = -1",
        "lights[0].spot_inner_cutoff",
        "outside",
    );
    bad_light(
        "spot_falloff = \"gltf\"\nspot_cutoff = 30\nspot_inner_cutoff = nan",
        "lights[0].spot_inner_cutoff",
        "finite",
    );
    bad_light(
        "spot_falloff = \"gltf\"\nspot_cutoff = 30\nspot_exponent = 2",
        "lights[0].spot_exponent",
        "does not apply",
    );
    // An inner angle without the glTF falloff is refused by the loader, naming the file's key.
    bad_light(
        "spot_cutoff = 30\nspot_inner_cutoff = 10",
        "light[0].spot_inner_cutoff",
        "needs spot_falloff",
    );
    let s = parse_scene(
        &scene_text(
            "",
            "spot_falloff = \"gltf\"\nspot_cutoff = 30\nspot_inner_cutoff = 10",
            "",
            "",
        ),
        Path::new(FILE),
    )
    .unwrap();
    assert_eq!(
        s.lights[0].spot.falloff,
        illum::scene::SpotFalloff::Smooth { inner_deg: 10.0 }
    );
}
