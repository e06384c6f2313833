//! Helpers shared by the tests against Blender Cycles references in tests/data/blender-*/:
//! the reference's folder, its image mean from cycles.json, a glTF export loaded at the
//! reference's size, illum's path-traced render of it and the per-pixel statistical check.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use glam::{DVec3, Vec3};
use illum::image::{Image, Rendered, read_exr};
use illum::scene::{Scene, load_gltf};
use illum::testing::{StatisticalComparison, StatisticalOptions, check_statistical};
use illum::trace::{TraceOptions, render};

/// Cycles' bounces (cycles.json) plus the camera segment and the last one to a light.
pub const MAX_DEPTH: u32 = 8 + 2;

/// tests/data/`name`.
pub fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

/// The mean of an image's colour per channel.
pub fn mean(img: &Image) -> Vec3 {
    let sum: DVec3 = img.pixels.iter().map(|p| p.truncate().as_dvec3()).sum();
    (sum / img.pixels.len() as f64).as_vec3()
}

/// Cycles' image mean per channel, as cycles.json in `dir` records it.
pub fn cycles_mean(dir: &Path) -> Vec3 {
    let info: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("cycles.json")).unwrap()).unwrap();
    let m = info["mean_rgb"].as_array().unwrap();
    Vec3::new(
        m[0].as_f64().unwrap() as f32,
        m[1].as_f64().unwrap() as f32,
        m[2].as_f64().unwrap() as f32,
    )
}

/// The glTF file `file` of `dir`, its image size set to cycles.exr's.
pub fn load_at_reference_size(dir: &Path, file: &str) -> Scene {
    let mut scene = load_gltf(&dir.join(file)).expect("load");
    let reference = read_exr(dir.join("cycles.exr")).unwrap().color;
    scene.settings.width = reference.width;
    scene.settings.height = reference.height;
    scene
}

/// The path tracer at `spp` and [`MAX_DEPTH`].
pub fn trace(scene: &Scene, spp: u32, seed: u64) -> Rendered {
    let opts = TraceOptions {
        spp,
        seed,
        max_depth: MAX_DEPTH,
        progress: false,
        ..TraceOptions::from_scene(scene)
    };
    render(scene, &opts).expect("render").rendered
}

/// The suite's per-pixel Welch test of `rendered` against cycles.exr in `dir`.
pub fn statistical(rendered: &Rendered, dir: &Path) -> StatisticalComparison {
    let options = StatisticalOptions {
        update: false,
        output_dir: Some(PathBuf::from(env!("CARGO_TARGET_TMPDIR"))),
        ..StatisticalOptions::default()
    };
    check_statistical(rendered, dir.join("cycles.exr"), &options).unwrap()
}

/// Asserts what every Blender reference asks of `rendered`: the image mean within 2 % of
/// Cycles' per channel, and the per-pixel statistical test against cycles.exr in `dir` passing.
pub fn assert_matches_cycles(rendered: &Rendered, dir: &Path) {
    let (got, want) = (mean(&rendered.color), cycles_mean(dir));
    let ratio = got / want;
    eprintln!("illum {got}, Cycles {want}, ratio {ratio}");
    assert!(
        (ratio - Vec3::ONE).abs().max_element() < 0.02,
        "image mean {got} vs Cycles {want}: ratio {ratio}"
    );
    let outcome = statistical(rendered, dir);
    eprintln!("{outcome}");
    assert!(outcome.passed, "{outcome}");
}
