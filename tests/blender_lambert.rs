//! glTF light units and spot falloff against Blender: a Lambertian Cornell-like box with one
//! point, one spot and one sun light, exported by Blender's own glTF exporter and rendered by
//! Cycles (tests/data/blender-lambert/, made by its make.py; see its README). The path tracer on
//! the imported file must give Cycles' image mean within 2 % per channel and pass the suite's
//! per-pixel statistical test against Cycles' mean and per-sample variance.

use std::path::{Path, PathBuf};

use glam::Vec3;
use illum::image::{Image, read_exr};
use illum::scene::{SpotFalloff, load_gltf};
use illum::testing::{StatisticalOptions, check_statistical};
use illum::trace::{TraceOptions, render};

/// Cycles' bounces (cycles.json) plus the camera segment and the last one to a light.
const MAX_DEPTH: u32 = 8 + 2;
const SPP: u32 = 128;

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/blender-lambert")
}

fn mean(img: &Image) -> Vec3 {
    let sum: glam::DVec3 = img.pixels.iter().map(|p| p.truncate().as_dvec3()).sum();
    (sum / img.pixels.len() as f64).as_vec3()
}

fn cycles_mean() -> Vec3 {
    let info: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(data().join("cycles.json")).unwrap())
            .unwrap();
    let m = info["mean_rgb"].as_array().unwrap();
    Vec3::new(
        m[0].as_f64().unwrap() as f32,
        m[1].as_f64().unwrap() as f32,
        m[2].as_f64().unwrap() as f32,
    )
}

fn trace(scene: &illum::scene::Scene, seed: u64) -> illum::image::Rendered {
    let opts = TraceOptions {
        spp: SPP,
        seed,
        max_depth: MAX_DEPTH,
        progress: false,
        ..TraceOptions::from_scene(scene)
    };
    render(scene, &opts).expect("render").rendered
}

fn scene() -> illum::scene::Scene {
    let mut scene = load_gltf(&data().join("box.gltf")).expect("load");
    let reference = read_exr(data().join("cycles.exr")).unwrap().color;
    scene.settings.width = reference.width;
    scene.settings.height = reference.height;
    scene
}

#[test]
fn path_tracer_matches_cycles_on_blenders_gltf_export() {
    let scene = scene();
    // The exporter's inner = outer · (1 − blend) = 35° · 0.6.
    assert!(scene.lights.iter().any(|l| matches!(
        l.spot.falloff,
        SpotFalloff::Smooth { inner_deg } if (inner_deg - 21.0).abs() < 1e-3
    )));
    let rendered = trace(&scene, 1);
    let (got, want) = (mean(&rendered.color), cycles_mean());
    let ratio = got / want;
    eprintln!("illum {got}, Cycles {want}, ratio {ratio}");
    assert!(
        (ratio - Vec3::ONE).abs().max_element() < 0.02,
        "image mean {got} vs Cycles {want}: ratio {ratio}"
    );
    let options = StatisticalOptions {
        update: false,
        output_dir: Some(PathBuf::from(env!("CARGO_TARGET_TMPDIR"))),
        ..StatisticalOptions::default()
    };
    let outcome = check_statistical(&rendered, data().join("cycles.exr"), &options).unwrap();
    eprintln!("{outcome}");
    assert!(outcome.passed, "{outcome}");
}

/// The test can fail: with the old units (÷ 683, π times too bright) or the old OpenGL
/// exponent standing in for glTF's spot falloff, the image is rejected.
#[test]
fn wrong_units_or_spot_falloff_are_rejected() {
    let options = StatisticalOptions {
        update: false,
        output_dir: Some(PathBuf::from(env!("CARGO_TARGET_TMPDIR"))),
        ..StatisticalOptions::default()
    };
    let reference = data().join("cycles.exr");
    let mut bright = scene();
    for l in &mut bright.lights {
        l.diffuse *= std::f32::consts::PI;
        l.specular *= std::f32::consts::PI;
    }
    let r = trace(&bright, 2);
    assert!(!check_statistical(&r, &reference, &options).unwrap().passed);
    // The previous importer's stand-in: cos^e with e = 13.8-ish chosen to agree at the mid
    // angle; e = ln(t_m²)/ln(cos θ_m) for inner 21°, outer 35°.
    let mut exponent = scene();
    for l in &mut exponent.lights {
        if let SpotFalloff::Smooth { inner_deg } = l.spot.falloff {
            let (i, o) = (
                inner_deg.to_radians() as f64,
                l.spot.cutoff_deg.to_radians() as f64,
            );
            let m = 0.5 * (i + o);
            let t = (m.cos() - o.cos()) / (i.cos() - o.cos());
            l.spot.exponent = ((t * t).ln() / m.cos().ln()) as f32;
            l.spot.falloff = SpotFalloff::Exponent;
        }
    }
    let r = trace(&exponent, 3);
    let outcome = check_statistical(&r, &reference, &options).unwrap();
    eprintln!("exponent stand-in: {outcome}, mean {}", mean(&r.color));
    assert!(!outcome.passed, "{outcome}");
}
