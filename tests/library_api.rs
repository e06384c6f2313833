//! illum as a library, used the way an outside crate uses it (and the README shows): only
//! the crate root's five verbs — load, render locally, render globally, compare, check — their
//! options and outputs, `illum::glam`, and the `image` module for files. Also the one meaning
//! of the `variance` layer: an EXR that `illum render` writes is read right by the statistical
//! test.

#[path = "cli_support/mod.rs"]
mod cli_support;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

use illum::glam::Vec4;
use illum::image::{SAMPLE_COUNT_LAYER, SAMPLE_VARIANCE_LAYER, read_exr};
use illum::{
    Check, CheckOptions, CompareOptions, Image, Metric, Outcome, RasterOptions, Rendered, Scene,
    StatisticalOptions, TraceOptions,
};

use cli_support::{illum as run_illum, scene as scene_path, stderr};

/// A small scene: the renders here only need to be the same size and lit.
fn small(mut scene: Scene) -> Scene {
    (scene.settings.width, scene.settings.height) = (24, 16);
    scene
}

/// Whether Vulkan works here; without it the local half of a test is skipped (under `CI` it
/// fails instead, as every Vulkan test does).
fn vulkan(result: &Result<illum::LocalRender, illum::RasterError>) -> bool {
    match result {
        Ok(_) => true,
        Err(e) if std::env::var_os("CI").is_none() => {
            eprintln!("skipping the local render: no Vulkan here ({e})");
            false
        }
        Err(e) => panic!("local render: {e}"),
    }
}

fn no_update() -> CheckOptions {
    CheckOptions {
        update: false,
        ..CheckOptions::new(Metric::Rmse, 1e-6)
    }
}

#[test]
fn load_render_both_ways_and_check() {
    // Load: a file (a &str path is enough) or the built-in scene.
    let from_file = illum::load(scene_path("point.toml")).expect("scenes/point.toml loads");
    assert_eq!(from_file.name, "point");
    let missing = illum::load("no/such/scene.toml").unwrap_err();
    assert!(
        missing.to_string().contains("no/such/scene.toml"),
        "{missing}"
    );
    let scene = small(illum::default_scene());

    // Render globally; then locally: both outputs are shaped alike.
    let trace = TraceOptions {
        spp: 4,
        ..TraceOptions::from_scene(&scene)
    };
    let global = illum::render_global(&scene, &trace).expect("path tracer");
    assert_eq!(
        (global.rendered.color.width, global.rendered.color.height),
        (24, 16)
    );
    assert_eq!(global.stats.spp_words(), "4 spp");
    assert!(global.rendered.layer(SAMPLE_VARIANCE_LAYER).is_some());

    let dir = tempfile::tempdir().unwrap();
    // Check: bless a reference from the render, then compare with it; a changed image fails,
    // and the assert form panics naming the metric and the pictures it wrote.
    let reference = dir.path().join("global.png");
    let bless = CheckOptions {
        update: true,
        ..no_update()
    };
    assert!(
        illum::check(&global, &reference, &Check::Metric(bless))
            .unwrap()
            .passed()
    );
    let same = illum::assert_check(&global, &reference, &Check::Metric(no_update()));
    assert!(same.to_string().contains("passed"), "{same}");
    let mut brighter: Rendered = global.rendered.clone();
    for p in &mut brighter.color.pixels {
        *p = (p.truncate() * 1.5 + 0.1).extend(p.w);
    }
    let outcome = illum::check(&brighter, &reference, &Check::Metric(no_update())).unwrap();
    assert!(!outcome.passed());
    let panic = catch_unwind(AssertUnwindSafe(|| {
        illum::assert_check(&brighter, &reference, &Check::Metric(no_update()))
    }))
    .expect_err("assert_check panics on a mismatch");
    let message = panic.downcast_ref::<String>().unwrap();
    assert!(
        message.contains("FAILED")
            && message.contains("rmse")
            && message.contains("global-difference.png"),
        "{message}"
    );

    let local = illum::render_local(&scene, &RasterOptions::default());
    if !vulkan(&local) {
        return;
    }
    let local = local.unwrap();
    assert_eq!(
        (local.rendered.color.width, local.rendered.color.height),
        (24, 16)
    );
    assert!(local.stats.triangles > 0 && !local.stats.device.is_empty());
    // The local image is lit, and unlike the global one carries no layers unless asked.
    assert!(local.rendered.color.pixels.iter().any(|p| p.x > 0.1));
    assert!(local.rendered.layers.is_empty());

    // The reusable renderer (many frames of one uploaded scene) returns the same shape, and
    // the same picture as the one-shot call.
    let mut renderer = illum::raster::Renderer::new(&RasterOptions::default()).unwrap();
    let gpu = renderer.upload(&scene).unwrap();
    let frame: illum::LocalRender = renderer.render(&gpu).unwrap();
    assert_eq!(frame.stats.triangles, local.stats.triangles);
    assert_eq!(frame.stats.device, local.stats.device);
    assert_eq!(frame.rendered.color.pixels, local.rendered.color.pixels);
}

#[test]
fn compare_and_debug_print_summaries() {
    let scene = small(illum::default_scene());
    let options = CompareOptions {
        trace: TraceOptions {
            spp: 4,
            ..TraceOptions::from_scene(&scene)
        },
        ..CompareOptions::default()
    };
    let comparison = match illum::compare(&scene, &options) {
        Ok(c) => c,
        Err(illum::CompareError::Raster(e)) if std::env::var_os("CI").is_none() => {
            eprintln!("skipping: no Vulkan here ({e})");
            return;
        }
        Err(e) => panic!("compare: {e}"),
    };
    assert!(comparison.flip.mean > 0.0 && comparison.flip.mean < 1.0);
    // `{:?}` of a FLIP result, and of the whole comparison (images, layers, the scene's
    // meshes), is a summary, not every pixel.
    let flip = format!("{:?}", comparison.flip);
    assert!(flip.len() < 400 && flip.contains("width: 24"), "{flip}");
    let all = format!("{comparison:?}");
    assert!(all.len() < 20_000, "{} characters", all.len());
    let dir = tempfile::tempdir().unwrap();
    let wrote = comparison.write(dir.path()).unwrap();
    assert!(wrote.iter().any(|p| p.ends_with("report.html")));
}

#[test]
fn every_options_struct_has_a_default_and_glam_is_reexported() {
    let image = Image::new(2, 2, Vec4::new(0.25, 0.5, 0.75, 1.0));
    let _ = (
        RasterOptions::default(),
        TraceOptions::default(),
        CompareOptions::default(),
        StatisticalOptions::default(),
        illum::image::PngOptions::default(),
        illum::image::ExrOptions::default(),
    );
    assert_eq!(CheckOptions::default().metric, Metric::FlipMean);
    assert!(matches!(Check::default(), Check::Metric(_)));
    assert_eq!(TraceOptions::default().spp, 64);
    assert_eq!(
        format!("{image:?}"),
        "Image { width: 2, height: 2, mean: [0.25, 0.5, 0.75, 1.0], .. }"
    );
    // One argument order: the thing acted on, then the path, then the options.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.png");
    illum::image::write_png(&image, &path, &Default::default()).unwrap();
    illum::testing::assert_render_matches(&image, &path, &no_update());
}

/// Renders the Cornell box with `illum render --mode global` into `name` (EXR).
fn render_exr(dir: &Path, name: &str, seed: &str) -> Rendered {
    let o = run_illum(
        &[
            "render",
            &scene_path("cbox-area.toml"),
            "--mode",
            "global",
            "--width",
            "24",
            "--height",
            "24",
            "--spp",
            "32",
            "--seed",
            seed,
            "--no-progress",
            "-o",
            name,
        ],
        dir,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    read_exr(dir.join(name)).unwrap()
}

/// The `variance` layer of `illum render` holds the variance of one sample: summed over the
/// image it matches the spread of single samples measured here independently, as the variance
/// over 64 seeds of one-sample renders of the same pixels (a layer holding the variance of the
/// 32-sample mean would be 32 times smaller, one multiplied by the count 32 times larger). The
/// statistical test reads the EXRs as they are: it accepts a second render against the first
/// and rejects a brighter one.
#[test]
fn statistical_test_reads_the_exr_that_illum_render_writes() {
    let dir = tempfile::tempdir().unwrap();
    let a = render_exr(dir.path(), "a.exr", "1");
    let b = render_exr(dir.path(), "b.exr", "2");
    let samples = a.layer(SAMPLE_COUNT_LAYER).expect("samples layer");
    assert!(samples.data.iter().all(|&n| n == 32.0));
    let layer_sum: f64 = a
        .layer(SAMPLE_VARIANCE_LAYER)
        .expect("variance layer")
        .data
        .iter()
        .map(|&v| v as f64)
        .sum();

    let scene = {
        let mut s = illum::load(scene_path("cbox-area.toml")).unwrap();
        (s.settings.width, s.settings.height) = (24, 24);
        s
    };
    const SEEDS: u64 = 64;
    let one_sample: Vec<Image> = (0..SEEDS)
        .map(|seed| {
            let options = TraceOptions {
                spp: 1,
                seed: 1000 + seed,
                layers: false,
                ..TraceOptions::from_scene(&scene)
            };
            let render = illum::render_global(&scene, &options).unwrap();
            assert_eq!(render.stats.spp_max, 1);
            render.rendered.color
        })
        .collect();
    let mut spread_sum = 0.0f64;
    for i in 0..a.color.pixels.len() {
        for c in 0..3 {
            let values: Vec<f64> = one_sample.iter().map(|im| im.pixels[i][c] as f64).collect();
            let mean = values.iter().sum::<f64>() / SEEDS as f64;
            let squares: f64 = values.iter().map(|v| (v - mean).powi(2)).sum();
            spread_sum += squares / (SEEDS - 1) as f64;
        }
    }
    let ratio = layer_sum / spread_sum;
    assert!(
        (0.6..1.6).contains(&ratio),
        "variance layer / variance of one sample, summed over the image: {ratio}"
    );

    let statistical = Check::Statistical(StatisticalOptions {
        update: false,
        ..StatisticalOptions::default()
    });
    let reference = dir.path().join("a.exr");
    let outcome = illum::assert_check(&b, &reference, &statistical);
    assert!(outcome.passed(), "{outcome}");
    // 50 % brighter: about 5 standard errors of the two means in a typical pixel (measured:
    // 86 % of pixels accept); a variance layer read 32 times too large would accept it.
    let mut brighter = b.clone();
    for p in &mut brighter.color.pixels {
        *p = (p.truncate() * 1.5).extend(p.w);
    }
    let Outcome::Statistical(outcome) = illum::check(&brighter, &reference, &statistical).unwrap()
    else {
        panic!("a statistical check gives a statistical outcome");
    };
    assert!(!outcome.passed && outcome.accepted < 0.95, "{outcome}");
}
