//! Property test: whatever bytes a `.gltf` or `.glb` file holds, `load_gltf` returns a result
//! and never panics. Inputs are random bytes, byte-mutated copies of a valid file, and valid
//! JSON with values swapped for hostile ones (so they pass the JSON parser and reach the
//! importer). Case counts are modest for 2-core CI.

mod gltf_support;

use std::path::PathBuf;

use gltf_support::{base64_decode, data, glb};
use illum::scene::load_gltf;
use proptest::prelude::*;
use serde_json::{Value, json};

fn base_json() -> String {
    std::fs::read_to_string(data("lights_camera.gltf")).unwrap()
}

/// A valid GLB: the base document's JSON with its buffer moved into the BIN chunk.
fn base_glb() -> Vec<u8> {
    let mut json: Value = serde_json::from_str(&base_json()).unwrap();
    let uri = json["buffers"][0]["uri"].as_str().unwrap().to_string();
    let bin = base64_decode(uri.split_once(";base64,").unwrap().1);
    json["buffers"][0] = json!({"byteLength": bin.len()});
    glb(&json, &bin)
}

/// Writes `bytes` to a fresh temporary file named `name` and loads it: it must not panic, and
/// an error must name the file (or, for a buffer file it refers to, that file's folder).
fn load_bytes(name: &str, bytes: &[u8]) {
    let dir = tempfile::tempdir().unwrap();
    let path: PathBuf = dir.path().join(name);
    std::fs::write(&path, bytes).unwrap();
    if let Err(e) = load_gltf(&path) {
        let message = e.to_string();
        assert!(
            message.contains(&dir.path().display().to_string()),
            "the error does not name the file: {message}"
        );
    }
}

/// Every value inside a JSON value (objects, arrays and leaves), as JSON pointers.
fn pointers(v: &Value, at: String, out: &mut Vec<String>) {
    match v {
        Value::Object(map) => {
            for (k, child) in map {
                out.push(format!("{at}/{k}"));
                pointers(child, format!("{at}/{k}"), out);
            }
        }
        Value::Array(items) => {
            for (i, child) in items.iter().enumerate() {
                out.push(format!("{at}/{i}"));
                pointers(child, format!("{at}/{i}"), out);
            }
        }
        _ => {}
    }
}

/// Values that break assumptions: zero, negatives, huge counts and offsets, wrong types.
fn hostile() -> impl Strategy<Value = Value> {
    prop_oneof![
        Just(json!(0)),
        Just(json!(-1)),
        Just(json!(1)),
        Just(json!(3)),
        Just(json!(7)),
        Just(json!(255)),
        Just(json!(4294967295u64)),
        Just(json!(18446744073709551615u64)),
        Just(json!(1e38)),
        Just(json!(-1e38)),
        Just(json!(0.5)),
        Just(json!(null)),
        Just(json!("")),
        Just(json!("POSITION")),
        Just(json!("data:;base64,")),
        Just(json!("%FF%FE")),
        Just(json!([])),
        Just(json!([0])),
        Just(json!({})),
        any::<i32>().prop_map(|i| json!(i)),
        any::<f32>()
            .prop_filter("JSON has no NaN or ∞", |f| f.is_finite())
            .prop_map(|f| json!(f)),
    ]
}

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(96)
}

proptest! {
    // PROPTEST_CASES raises the count for a longer local hunt.
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        load_bytes("random.gltf", &bytes);
        load_bytes("random.glb", &bytes);
    }

    #[test]
    fn random_glb_headers_never_panic(
        version in prop_oneof![Just(2u32), any::<u32>()],
        length in any::<u32>(),
        rest in proptest::collection::vec(any::<u8>(), 0..256),
    ) {
        let mut bytes = b"glTF".to_vec();
        bytes.extend(version.to_le_bytes());
        bytes.extend(length.to_le_bytes());
        bytes.extend(rest);
        load_bytes("header.glb", &bytes);
    }

    #[test]
    fn byte_mutated_files_never_panic(
        edits in proptest::collection::vec(
            (any::<prop::sample::Index>(), any::<u8>(), 0u8..3),
            1..8,
        ),
        glb in any::<bool>(),
    ) {
        let mut bytes = if glb { base_glb() } else { base_json().into_bytes() };
        for (at, byte, kind) in edits {
            let i = at.index(bytes.len().max(1));
            match kind {
                0 if i < bytes.len() => bytes[i] = byte,
                1 => bytes.insert(i.min(bytes.len()), byte),
                _ if i < bytes.len() => { bytes.remove(i); }
                _ => {}
            }
        }
        load_bytes(if glb { "mutated.glb" } else { "mutated.gltf" }, &bytes);
    }

    #[test]
    fn hostile_json_values_never_panic(
        edits in proptest::collection::vec((any::<prop::sample::Index>(), hostile()), 1..5),
    ) {
        let mut json: Value = serde_json::from_str(&base_json()).unwrap();
        for (at, value) in edits {
            let mut paths = Vec::new();
            pointers(&json, String::new(), &mut paths);
            if paths.is_empty() {
                break;
            }
            let pointer = &paths[at.index(paths.len())];
            if let Some(slot) = json.pointer_mut(pointer) {
                *slot = value;
            }
        }
        load_bytes("hostile.gltf", &serde_json::to_vec(&json).unwrap());
    }
}
