//! Every loader reads only regular files within its format's size limit (docs/scene-format.md,
//! "Input limits"), and says so before reading: `/dev/zero` as an OBJ, MTL or glTF buffer grew
//! without bound, a 2 GB sparse TOML made the parser ask for 14.7 GB, a 2 GB OBJ peaked at
//! 4.2 GB. The oversize files here are sparse (`set_len`), so they cost no disk.

use std::path::{Path, PathBuf};
use std::process::Command;

use illum::scene::{load_gltf, load_scene};

const MIB: u64 = 1 << 20;
const GIB: u64 = 1 << 30;

fn sparse(path: &Path, len: u64) {
    std::fs::File::create(path).unwrap().set_len(len).unwrap();
}

fn zero_link(dir: &Path, name: &str) -> PathBuf {
    let link = dir.join(name);
    std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
    link
}

fn error(path: &Path) -> String {
    load_scene(path).unwrap_err().to_string()
}

/// A triangle OBJ whose MTL is `mtl`.
fn obj_with_mtl(dir: &Path, mtl: &str) -> PathBuf {
    let obj = dir.join("t.obj");
    std::fs::write(
        &obj,
        format!("mtllib {mtl}\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
    )
    .unwrap();
    obj
}

/// A triangle glTF whose one buffer is the file `uri` with `byte_length` declared.
fn gltf_with_buffer(dir: &Path, uri: &str, byte_length: u64) -> PathBuf {
    let path = dir.join("t.gltf");
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"buffers":[{{"uri":"{uri}","byteLength":{byte_length}}}],
        "bufferViews":[{{"buffer":0,"byteLength":36}}],
        "accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3",
        "min":[0,0,0],"max":[1,1,0]}}],
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],
        "nodes":[{{"mesh":0}}],"scenes":[{{"nodes":[0]}}],"scene":0}}"#
    );
    std::fs::write(&path, json).unwrap();
    path
}

#[test]
fn dev_zero_is_refused_as_every_kind_of_input() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for name in ["zero.obj", "zero.toml", "zero.gltf", "zero.glb"] {
        let link = zero_link(d, name);
        let e = error(&link);
        assert!(
            e.contains(&link.display().to_string()) && e.contains("a character device"),
            "{e}"
        );
    }
    zero_link(d, "zero.mtl");
    let e = error(&obj_with_mtl(d, "zero.mtl"));
    assert!(
        e.contains("t.obj") && e.contains("zero.mtl") && e.contains("not a regular file"),
        "{e}"
    );
    zero_link(d, "zero.bin");
    let e = load_gltf(&gltf_with_buffer(d, "zero.bin", 36))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("zero.bin") && e.contains("not a regular file"),
        "{e}"
    );
}

#[test]
fn fifos_and_directories_are_refused_without_blocking() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe.toml");
    let status = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(status.success());
    // Opening a FIFO with no writer would block here forever.
    let e = error(&fifo);
    assert!(
        e.contains("pipe.toml: is a FIFO, not a regular file"),
        "{e}"
    );
    let folder = dir.path().join("folder.obj");
    std::fs::create_dir(&folder).unwrap();
    let e = error(&folder);
    assert!(e.contains("folder.obj: is a directory"), "{e}");
}

#[test]
fn oversize_files_are_refused_before_they_are_read() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (name, limit, words) in [
        ("big.toml", 16 * MIB, "16 MiB"),
        ("big.obj", GIB, "1 GiB"),
        ("big.gltf", 512 * MIB, "512 MiB"),
        ("big.glb", 2 * GIB, "2 GiB"),
    ] {
        let path = d.join(name);
        sparse(&path, limit + 1);
        let e = error(&path);
        assert!(
            e.contains(&path.display().to_string()) && e.contains(&format!("limit of {words}")),
            "{name}: {e}"
        );
    }
    sparse(&d.join("big.mtl"), 16 * MIB + 1);
    let e = error(&obj_with_mtl(d, "big.mtl"));
    assert!(
        e.contains("big.mtl") && e.contains("limit of 16 MiB"),
        "{e}"
    );
    sparse(&d.join("big.bin"), 2 * GIB + 1);
    let e = load_gltf(&gltf_with_buffer(d, "big.bin", 36))
        .unwrap_err()
        .to_string();
    assert!(e.contains("big.bin") && e.contains("limit of 2 GiB"), "{e}");
    // Buffers that together declare more than 2 GiB are refused before any is read.
    let e = load_gltf(&gltf_with_buffer(d, "big.bin", 2 * GIB + 1))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("t.gltf") && e.contains("buffers[0].byteLength") && e.contains("2 GiB"),
        "{e}"
    );
}

#[test]
fn the_command_line_reports_a_bad_input_with_exit_1() {
    let dir = tempfile::tempdir().unwrap();
    let link = zero_link(dir.path(), "zero.obj");
    let out = Command::new(env!("CARGO_BIN_EXE_illum"))
        .arg("info")
        .arg(&link)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("zero.obj") && stderr.contains("not a regular file"),
        "{stderr}"
    );
}
