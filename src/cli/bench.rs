//! `illum bench SCENE -o DIR`: run time against error, written as CSV and charts.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use clap::Args;
use illum::benchmark::{self, BenchOptions, Method};
use illum::scene;

use super::render_flags::{self, LocalFlags, PathFlags};
use super::scene_flags::SetFlags;
use super::values;

#[derive(Debug, Args)]
#[command(after_help = "\
Writes DIR/bench.csv (method, shading, tessellation, spp, seconds, rmse,
relmse, flip, triangles, ambient), DIR/bench.png and DIR/bench.svg, and caches
the rendered reference as DIR/reference-<scene hash>-<spp>spp.exr.

Examples:
  illum bench scenes/cbox-area.toml -o out/bench-cbox --time 30s
  illum bench scenes/spotlight.toml -o out/bench-spot --reference-spp 512 \\
      --tessellation 0.5,1,2")]
pub struct BenchArgs {
    /// Scene file: .toml (tessellation sweep available), .obj, .gltf or .glb.
    pub scene: PathBuf,
    #[command(flatten)]
    pub set: SetFlags,
    /// Output directory.
    #[arg(short, long, default_value = "out/bench")]
    pub output: PathBuf,
    /// Path tracer: largest samples per pixel of the sweep (1, 2, 4, ... up to this).
    #[arg(long, default_value_t = 256, value_parser = values::at_least_one())]
    pub max_spp: u32,
    /// Path tracer: stop the sweep before its renders add up to more than this, e.g. 30s.
    #[arg(long, value_parser = values::positive_duration, default_value = "30s")]
    pub time: Duration,
    /// A converged reference image (EXR, or PNG read as linear) instead of rendering one.
    #[arg(long)]
    pub reference: Option<PathBuf>,
    /// Samples per pixel of the reference rendered (and cached in DIR) when none is given.
    #[arg(long, default_value_t = 1024, value_parser = values::at_least_one())]
    pub reference_spp: u32,
    /// Image width (overrides the scene's; smaller is faster; alone, keeps the aspect ratio).
    #[arg(long, value_parser = values::image_side())]
    pub width: Option<u32>,
    /// Image height (overrides the scene's; alone, the width keeps the scene's aspect ratio).
    #[arg(long, value_parser = values::image_side())]
    pub height: Option<u32>,
    /// Local: tessellation factors on the scene's primitives (1 = as the file has them).
    #[arg(long, value_delimiter = ',', default_value = "0.25,0.5,1,2", value_parser = values::positive_f64)]
    pub tessellation: Vec<f64>,
    /// Leave out the local model (no Vulkan needed).
    #[arg(long)]
    pub no_local: bool,
    /// The local renderer's options; --shading benchmarks that shading alone instead of all
    /// three.
    #[command(flatten)]
    pub local: LocalFlags,
    #[command(flatten)]
    pub path: PathFlags,
}

pub fn bench(args: &BenchArgs, quiet: bool) -> anyhow::Result<ExitCode> {
    let mut scene = args.set.load(Some("bench"), Some(&args.scene))?;
    values::apply_size("bench", &mut scene, args.width, args.height)?;
    // --seed and --max-depth reach every path-traced render through the scene.
    render_flags::apply(&mut scene, &args.local, &args.path);
    // The loader validated everything; only the settings changed since.
    scene::validate_settings(&scene, &args.scene)?;
    let defaults = BenchOptions::default();
    let options = BenchOptions {
        max_spp: args.max_spp,
        time_budget: Some(args.time),
        reference: args.reference.clone(),
        reference_spp: args.reference_spp,
        tessellation: args.tessellation.clone(),
        local: !args.no_local,
        shadings: match args.local.shading() {
            Some(shading) => vec![shading],
            None => defaults.shadings.clone(),
        },
        raster: args.local.raster_options(defaults.raster.clone()),
        threads: args.path.threads,
        ..defaults
    };
    if !quiet {
        eprintln!(
            "bench: {} at {}x{}",
            args.scene.display(),
            scene.settings.width,
            scene.settings.height
        );
    }
    let report = benchmark::run(&scene, &args.scene, &args.output, &options)?;
    let files = benchmark::write_report(&report, &args.output)?;
    if !quiet {
        eprintln!(
            "reference: {}{}",
            report.reference.display(),
            if report.reference_rendered {
                " (rendered now)"
            } else {
                ""
            }
        );
        if let Some(why) = &report.local_skipped {
            eprintln!("local model left out: {why}");
        }
        println!(
            "{:<22} {:<8} {:>6} {:>6} {:>10} {:>10} {:>10} {:>7}",
            "method", "shading", "tess", "spp", "seconds", "rmse", "relmse", "flip"
        );
        for r in &report.rows {
            println!(
                "{:<22} {:<8} {:>6} {:>6} {:>10.4} {:>10.5} {:>10.5} {:>7.4}",
                r.method.name(),
                r.shading
                    .map(|s| format!("{s:?}").to_lowercase())
                    .unwrap_or_default(),
                r.tessellation.map(|t| t.to_string()).unwrap_or_default(),
                r.spp.map(|s| s.to_string()).unwrap_or_default(),
                r.seconds,
                r.errors.rmse,
                r.errors.relmse,
                r.errors.flip
            );
        }
        if let Some(r) = report
            .rows
            .iter()
            .find(|r| r.method == Method::LocalFittedAmbient)
            && let Some(g) = r.ambient
        {
            eprintln!("fitted global ambient (first shading/tessellation): {g}");
        }
        for f in files {
            println!("wrote {}", f.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}
