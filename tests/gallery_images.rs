//! Image tests of the gallery scenes in both modes against committed references in
//! `tests/data/references/` (bless with `ILLUM_UPDATE_REFERENCES=1 cargo test --test
//! gallery_images`, then look at every image before committing it).
//!
//! Local (Vulkan) renders are deterministic on one driver, so they are compared with a FLIP
//! threshold: 0 on the lavapipe that blessed them, but a real GPU rasterises silhouettes and
//! rounds interpolants differently. Each threshold sits above what a 1/16-pixel shift of the
//! camera costs at 96 pixels wide (Vulkan promises only 4 bits of sub-pixel precision: our
//! stand-in for another rasteriser; measured above each
//! constant) and below what a 5 % dimmer light costs, near the geometric mean of the two (`planted_light_change_fails`).
//!
//! Path-traced renders are noisy: they are tested statistically (per-pixel Welch t-test,
//! Šidák-corrected, ≥ 99.75 % of pixels accept) against a 512-spp reference with its
//! per-sample variance, rendered with another seed than the test's 64 spp (at 16 and 32 spp
//! the per-pixel variance estimates of the Cornell box's long paths are too rough: independent
//! renders fail or barely pass; at 64 spp they accept 99.98-100 % of pixels).

use std::path::{Path, PathBuf};

use glam::{Mat4, Vec3};
use illum::check::{self, Mode};
use illum::image::{
    ExrOptions, ExrPrecision, Layer, Rendered, SAMPLE_COUNT_LAYER, SAMPLE_VARIANCE_LAYER, write_exr,
};
use illum::raster::RasterOptions;
use illum::scene::{Camera, Scene, load_scene};
use illum::testing::{
    self, Artifacts, Check, CheckOptions, Metric, StatisticalOptions, check_render,
    update_requested,
};
use illum::trace::TraceOptions;

const LOCAL_WIDTH: u32 = 96;
const GLOBAL_WIDTH: u32 = 64;
const TEST_SPP: u32 = 64;
const REFERENCE_SPP: u32 = 512;

fn reference(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/data/references/{name}"))
}

/// The gallery scene at `width` pixels wide, its aspect kept.
fn scene(file: &str, width: u32) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(file);
    let mut s = load_scene(&path).unwrap();
    let h = (width as f32 * s.settings.height as f32 / s.settings.width as f32).round() as u32;
    s.settings.width = width;
    s.settings.height = h.max(1);
    s
}

/// A renderer here, or a skip (never under CI).
fn vulkan() -> bool {
    match illum::raster::Renderer::new(&RasterOptions::default()) {
        Ok(_) => true,
        Err(e) if std::env::var_os("CI").is_some() => {
            panic!("CI is set and Vulkan is unavailable: {e}")
        }
        Err(e) => {
            eprintln!("skipping: no Vulkan here ({e})");
            false
        }
    }
}

fn local(scene: &Scene) -> Rendered {
    illum::raster::render(scene, &RasterOptions::default())
        .unwrap()
        .rendered
}

/// Moves the image by 1/16 pixel in x and y (through the projection): Vulkan only promises
/// 4 bits of sub-pixel precision, so another driver may snap vertices that far apart.
fn shifted(s: &Scene) -> Scene {
    let mut t = s.clone();
    // NDC spans 2 over the width: 1/16 pixel is 2/16 / width.
    let shift = Mat4::from_translation(Vec3::new(
        0.125 / s.settings.width as f32,
        0.125 / s.settings.height as f32,
        0.0,
    ));
    t.camera = Camera::Matrices {
        view: s.camera.view(),
        projection: shift * s.camera.projection(s.settings.aspect()),
    };
    t
}

/// Every light 5 % dimmer.
fn dimmer(s: &Scene) -> Scene {
    let mut t = s.clone();
    for l in &mut t.lights {
        l.diffuse *= 0.95;
        l.specular *= 0.95;
    }
    t
}

fn flip_mean(image: &Rendered, reference: &Path, threshold: f64) -> testing::MetricComparison {
    let options = CheckOptions {
        update: false,
        artifacts: Artifacts::Never,
        ..CheckOptions::new(Metric::FlipMean, threshold)
    };
    check_render(&image.color, reference, &options).unwrap()
}

/// Renders `file` locally and compares it with its committed PNG; also checks that the
/// threshold accepts the 1/16-pixel shift and rejects the 5 % dimmer light.
fn local_test(file: &str, threshold: f64) {
    if !vulkan() {
        return;
    }
    let s = scene(file, LOCAL_WIDTH);
    let name = file.trim_end_matches(".toml");
    let path = reference(&format!("{name}-local.png"));
    let options = CheckOptions::new(Metric::FlipMean, threshold);
    testing::assert_render_matches(local(&s), &path, &options);
    if update_requested() {
        return;
    }
    let shift = flip_mean(&local(&shifted(&s)), &path, threshold);
    let planted = flip_mean(&local(&dimmer(&s)), &path, threshold);
    eprintln!(
        "{file}: 1/16-pixel shift {:.4}, 5 % dimmer {:.4}",
        shift.value, planted.value
    );
    assert!(
        shift.passed,
        "threshold too tight for another rasteriser: {shift}"
    );
    assert!(!planted.passed, "a 5 % dimmer light must fail: {planted}");
}

// Thresholds: FLIP mean; measured (1/16-pixel shift, 5 % dimmer light) in the comments.

#[test]
fn spotlight_local() {
    local_test("spotlight.toml", SPOTLIGHT);
}
// Measured: shift 0.0052, dimmer 0.0187.
const SPOTLIGHT: f64 = 0.010;

#[test]
fn shading_modes_local() {
    local_test("shading-modes.toml", SHADING_MODES);
}
// Measured: shift 0.0165 (the faceted flat sphere's edges), dimmer 0.0491.
const SHADING_MODES: f64 = 0.028;

#[test]
fn two_sided_local() {
    local_test("two-sided.toml", TWO_SIDED);
}
// Measured: shift 0.0078, dimmer 0.0380.
const TWO_SIDED: f64 = 0.017;

#[test]
fn three_lights_local() {
    local_test("three-lights.toml", THREE_LIGHTS);
}
// Measured: shift 0.0154, dimmer 0.1147.
const THREE_LIGHTS: f64 = 0.040;

/// Keeps only what the statistical test reads, so the committed EXR stays small.
fn statistics_only(mut r: Rendered) -> Rendered {
    r.layers
        .retain(|l: &Layer| l.name == SAMPLE_VARIANCE_LAYER || l.name == SAMPLE_COUNT_LAYER);
    r
}

fn global(s: &Scene, spp: u32, seed: u64) -> Rendered {
    let opts = TraceOptions {
        spp,
        seed,
        progress: false,
        ..TraceOptions::from_scene(s)
    };
    check::render(s, Mode::Global, &RasterOptions::default(), &opts).unwrap()
}

fn statistical(image: &Rendered, reference: &Path) -> testing::StatisticalComparison {
    // Failure pictures go to Cargo's scratch folder, not beside the committed reference.
    let options = StatisticalOptions {
        update: false,
        output_dir: Some(PathBuf::from(env!("CARGO_TARGET_TMPDIR"))),
        ..StatisticalOptions::default()
    };
    testing::check_statistical(image, reference, &options).unwrap()
}

/// Blesses (with `ILLUM_UPDATE_REFERENCES`) a 512-spp reference, or tests a 64-spp
/// render against it; returns the scene and reference path for further checks.
fn global_test(file: &str) -> Option<(Scene, PathBuf)> {
    let s = scene(file, GLOBAL_WIDTH);
    let name = file.trim_end_matches(".toml");
    let path = reference(&format!("{name}-global.exr"));
    if update_requested() {
        let r = statistics_only(global(&s, REFERENCE_SPP, 0x5eed));
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        // 32-bit: where only pixel jitter varies (the default scene's spheres under a point
        // light) the standard error is below half-float rounding, and a half reference fails.
        let exr = ExrOptions {
            precision: ExrPrecision::F32,
            alpha: false,
            ..ExrOptions::default()
        };
        write_exr(&r.color, &r.layers, &path, &exr).unwrap();
        return None;
    }
    let outcome = statistical(&global(&s, TEST_SPP, 1), &path);
    assert!(outcome.passed, "{outcome}");
    Some((s, path))
}

#[test]
fn cbox_area_global() {
    let Some((s, path)) = global_test("cbox-area.toml") else {
        return;
    };
    // Planted: the red wall painted white (fails ~16 % of pixels). The per-pixel test at 64 spp
    // cannot see a 5 % brighter light (measured: 99.76 % accept; each pixel's standard error
    // is larger than 5 %), but a changed material fails it clearly.
    let mut white = s.clone();
    for o in &mut white.objects {
        if o.name.ends_with("leftwall") {
            o.material.front.diffuse = Vec3::new(0.725, 0.71, 0.68);
            o.material.back.diffuse = o.material.front.diffuse;
        }
    }
    assert_ne!(white, s, "the planted change found the wall");
    let planted = statistical(&global(&white, TEST_SPP, 1), &path);
    assert!(!planted.passed, "a white left wall must fail: {planted}");
}

#[test]
fn default_scene_global() {
    global_test("default.toml");
}

#[test]
fn statistical_check_is_what_illum_check_runs() {
    // The same comparison through the `illum check` library entry point.
    let Some((s, path)) = global_test("default.toml") else {
        return;
    };
    let opts = TraceOptions {
        spp: TEST_SPP,
        seed: 9,
        ..TraceOptions::from_scene(&s)
    };
    let check = Check::Statistical(StatisticalOptions {
        update: false,
        ..StatisticalOptions::default()
    });
    let outcome = check::check_scene(
        &s,
        Mode::Global,
        &path,
        &check,
        &RasterOptions::default(),
        &opts,
    )
    .unwrap();
    assert!(outcome.passed(), "{outcome}");
}
