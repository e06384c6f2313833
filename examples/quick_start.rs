//! Quick start: illum's five verbs as a library — load a scene, render it locally (OpenGL's
//! fixed-function model on Vulkan) and globally (the path tracer), compare the two, and check a
//! render against a reference.
//!
//! `cargo run --release --example quick_start [SCENE] [OUT_DIR]` (default: the built-in scene
//! into `out/quick-start/`). The first run blesses `OUT_DIR/reference.exr`; later runs test a
//! new render against it with the statistical test.

use std::error::Error;
use std::path::PathBuf;

use illum::image::{ExrOptions, PngOptions, write_exr, write_png};
use illum::{Check, CompareOptions, RasterOptions, StatisticalOptions, TraceOptions};

fn main() -> Result<(), Box<dyn Error>> {
    let mut args = std::env::args().skip(1);
    // 1. Load: a scene file (TOML, OBJ or glTF), or the built-in one.
    let scene = match args.next() {
        Some(path) => illum::load(path)?,
        None => illum::default_scene(),
    };
    let out = PathBuf::from(args.next().unwrap_or_else(|| "out/quick-start".into()));
    std::fs::create_dir_all(&out)?;

    // 2. Render locally.
    let local = illum::render_local(&scene, &RasterOptions::default())?;
    let local_png = out.join("local.png");
    write_png(&local.rendered.color, &local_png, &PngOptions::default())?;
    println!(
        "local: {} triangles on {} in {:.3} s -> {}",
        local.stats.triangles,
        local.stats.device,
        local.stats.time.as_secs_f64(),
        local_png.display()
    );

    // 3. Render globally, with the scene's settings (spp, depth, seed).
    let trace = TraceOptions::from_scene(&scene);
    let global = illum::render_global(&scene, &trace)?;
    let global_exr = out.join("global.exr");
    let exr = ExrOptions::default();
    write_exr(
        &global.rendered.color,
        &global.rendered.layers,
        &global_exr,
        &exr,
    )?;
    println!(
        "global: {} in {:.3} s -> {}",
        global.stats.spp_words(),
        global.stats.time.as_secs_f64(),
        global_exr.display()
    );

    // 4. Compare local with global: metrics, maps, the fitted ambient and report.html.
    let options = CompareOptions {
        trace: trace.clone(),
        ..CompareOptions::default()
    };
    let comparison = illum::compare(&scene, &options)?;
    comparison.write(out.join("compare"))?;
    println!(
        "compare: FLIP mean {:.4}, RMSE {:.4}, fitted ambient {:?} -> {}",
        comparison.flip.mean,
        comparison.metrics.rmse.all,
        comparison.fit.ambient,
        out.join("compare/report.html").display()
    );

    // 5. Check: a render against a reference EXR (mean, variance of one sample, sample counts)
    // with the per-pixel statistical test. The first run blesses this render as the reference;
    // later runs test an independent render (another seed) against it.
    let reference = out.join("reference.exr");
    let bless = !reference.exists();
    let tested = if bless {
        global
    } else {
        let seed = trace.seed.wrapping_add(1);
        illum::render_global(&scene, &TraceOptions { seed, ..trace })?
    };
    let check = Check::Statistical(StatisticalOptions {
        update: bless,
        ..StatisticalOptions::default()
    });
    let outcome = illum::check(&tested, &reference, &check)?;
    println!("check: {outcome}");
    if !outcome.passed() {
        std::process::exit(1);
    }
    Ok(())
}
