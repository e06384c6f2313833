//! glTF files that are wrong in one place: each is rejected with an error naming the file and
//! the field, never a panic. The files are edited copies of tests/data/gltf/lights_camera.gltf.

mod gltf_support;

use gltf_support::*;
use illum::scene::{SceneError, load_gltf};
use serde_json::json;

#[test]
fn index_out_of_range_is_rejected() {
    let (field, message) = invalid_field(load_edited(|j| {
        j["accessors"].as_array_mut().unwrap().push(json!(
            {"bufferView": 0, "componentType": 5126, "count": 2, "type": "VEC3",
             "min": [0.0, 0.0, 0.0], "max": [1.0, 0.0, 0.0]}));
        j["meshes"][2]["primitives"][0]["attributes"]["POSITION"] = json!(4);
    }));
    assert_eq!(field, "meshes[2].primitives[0].indices");
    assert!(
        message.contains("index 2 is 2") && message.contains("only 2 vertices"),
        "{message}"
    );
}

#[test]
fn wrong_accessor_type_is_rejected() {
    let (field, message) = invalid_field(load_edited(|j| {
        j["accessors"]
            .as_array_mut()
            .unwrap()
            .push(json!({"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC2"}));
        j["meshes"][2]["primitives"][0]["attributes"]["NORMAL"] = json!(4);
    }));
    assert_eq!(
        field,
        "meshes[2].primitives[0].attributes.NORMAL (accessor 4)"
    );
    assert!(message.contains("expected Vec3"), "{message}");
    // Texture coordinates as plain (not normalised) integers have no meaning.
    let (field, message) = invalid_field(load_edited(|j| {
        j["accessors"]
            .as_array_mut()
            .unwrap()
            .push(json!({"bufferView": 2, "componentType": 5123, "count": 3, "type": "VEC2"}));
        j["meshes"][2]["primitives"][0]["attributes"]["TEXCOORD_0"] = json!(4);
    }));
    assert_eq!(
        field,
        "meshes[2].primitives[0].attributes.TEXCOORD_0 (accessor 4)"
    );
    assert!(message.contains("U16"), "{message}");
}

#[test]
fn accessor_overrunning_its_view_is_rejected() {
    let (field, message) = invalid_field(load_edited(|j| {
        j["accessors"][3]["count"] = json!(30);
    }));
    assert_eq!(field, "meshes[0].primitives[0].indices (accessor 3)");
    assert!(message.contains("overrun"), "{message}");
}

#[test]
fn malformed_extras_are_rejected() {
    let (field, message) = invalid_field(load_edited(|j| {
        j["materials"][1]["extras"]["illum"]["diffuse"] = json!([1.0, 2.0]);
    }));
    assert_eq!(field, "materials[1].extras.illum");
    assert!(message.contains("length 2"), "{message}");
    let (_, message) = invalid_field(load_edited(|j| {
        j["materials"][1]["extras"]["illum"]["shinyness"] = json!(3.0);
    }));
    assert!(message.contains("shinyness"), "{message}");
    let (field, _) = invalid_field(load_edited(|j| {
        j["materials"][1]["extras"]["illum"]["shininess"] = json!(-1.0);
    }));
    assert_eq!(field, "materials[1].extras.illum.shininess");
    // Other tools' extras are not ours to judge.
    assert!(load_edited(|j| j["materials"][1]["extras"] = json!({"blender": 1})).is_ok());
}

#[test]
fn spot_cone_out_of_range_is_rejected() {
    let (field, _) = invalid_field(load_edited(|j| {
        j["extensions"]["KHR_lights_punctual"]["lights"][1]["spot"]["outerConeAngle"] = json!(2.0);
    }));
    assert_eq!(field, "KHR_lights_punctual.lights[1].spot.outerConeAngle");
    let (field, _) = invalid_field(load_edited(|j| {
        j["extensions"]["KHR_lights_punctual"]["lights"][1]["spot"]["innerConeAngle"] = json!(0.6);
    }));
    assert_eq!(field, "KHR_lights_punctual.lights[1].spot.innerConeAngle");
}

#[test]
fn node_cycle_is_rejected() {
    let (field, message) = invalid_field(load_edited(|j| j["nodes"][3]["children"] = json!([0])));
    assert_eq!(field, "nodes[0]");
    assert!(message.contains("reached twice"), "{message}");
}

#[test]
fn broken_containers_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("short.glb");
    let mut bytes = quad_glb();
    bytes.truncate(40);
    std::fs::write(&path, &bytes).unwrap();
    let err = load_gltf(&path).unwrap_err();
    assert!(matches!(err, SceneError::Gltf { .. }), "{err}");
    assert!(
        err.to_string().contains("short.glb") && err.to_string().contains("GLB"),
        "{err}"
    );
    let err = load_gltf(&dir.path().join("missing.gltf")).unwrap_err();
    assert!(matches!(err, SceneError::Io { .. }), "{err}");
    let err = load_edited(|j| j["buffers"][0]["uri"] = json!("data:;base64,@@@@")).unwrap_err();
    assert!(err.to_string().contains("buffers[0].uri"), "{err}");
}

#[test]
fn dangling_position_accessor_is_an_error_not_a_panic() {
    // gltf-json 1.4.1's own validation would index out of bounds here.
    let (field, message) = invalid_field(load_edited(|j| {
        j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(4294967295u64);
    }));
    assert_eq!(field, "meshes[0].primitives[0].attributes.POSITION");
    assert!(message.contains("does not exist"), "{message}");
}

#[test]
fn required_unknown_extension_is_rejected() {
    let err = load_edited(|j| j["extensionsRequired"] = json!(["KHR_draco_mesh_compression"]))
        .unwrap_err();
    assert!(matches!(err, SceneError::Gltf { .. }), "{err}");
    assert!(err.to_string().contains("extensionsRequired"), "{err}");
}

#[test]
fn dangling_light_references_are_errors() {
    let err = load_edited(|j| j["extensions"] = json!({})).unwrap_err();
    assert!(err.to_string().contains("nodes[5]"), "{err}");
    let err = load_edited(|j| {
        j["nodes"][5]["extensions"]["KHR_lights_punctual"]["light"] = json!(3);
    })
    .unwrap_err();
    assert!(err.to_string().contains("nodes[5]"), "{err}");
}
