//! `illum compare SCENE -o DIR`: render both ways, compare, write images, summary and report.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::Context;
use clap::Args;
use illum::compare::{self, CompareOptions, Reference};
use illum::image::{Encoding, read_image};
use illum::raster::RasterOptions;
use illum::scene::{self, Shading};
use illum::trace::TraceOptions;

use super::choices::ShadingArg;
use super::values;

#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Scene file: .toml, .obj (+ .mtl), .gltf or .glb.
    pub scene: PathBuf,
    /// Output directory (created if missing).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Local: shading of objects without their own override [default: the scene's
    /// `shading`, gouraud unless it says].
    #[arg(long, value_enum)]
    pub shading: Option<ShadingArg>,
    /// Global: samples per pixel [default: the scene's `spp`, 64 unless it says].
    #[arg(long, value_parser = values::at_least_one(), conflicts_with_all = ["time", "target_error"])]
    pub spp: Option<u32>,
    /// Global: render for this long instead, e.g. 10s, 2m.
    #[arg(long, value_parser = values::positive_duration, conflicts_with = "target_error")]
    pub time: Option<Duration>,
    /// Global: render until the relative standard error of the image mean is below this.
    #[arg(long, value_parser = values::positive_f64)]
    pub target_error: Option<f64>,
    /// Also measure both renders against this image (.png read as stored, or .exr).
    #[arg(long)]
    pub reference: Option<PathBuf>,
    /// Image width (overrides the scene's; alone, the height keeps the scene's aspect ratio).
    #[arg(long, value_parser = values::image_side())]
    pub width: Option<u32>,
    /// Image height (overrides the scene's; alone, the width keeps the scene's aspect ratio).
    #[arg(long, value_parser = values::image_side())]
    pub height: Option<u32>,
    /// Local: Vulkan device index or part of its name.
    #[arg(long)]
    pub device: Option<String>,
    /// Global: worker threads, 1 to 4096 (default: every core).
    #[arg(long, value_parser = values::threads())]
    pub threads: Option<usize>,
    /// Global: path segments from the camera [default: the scene's `max_depth`, 8 unless it
    /// says].
    #[arg(long, value_parser = values::at_least_one())]
    pub max_depth: Option<u32>,
    /// Global: no progress bar.
    #[arg(long)]
    pub no_progress: bool,
    /// The render PNGs and the report's initial display (the report can switch it). The
    /// default is OpenGL's linear, clamped output, which compares with OpenGL directly.
    #[command(flatten)]
    pub display: super::display::DisplayArgs,
}

pub fn compare(args: &CompareArgs, quiet: bool) -> anyhow::Result<ExitCode> {
    let mut scene = scene::load_scene(&args.scene)?;
    values::apply_size("compare", &mut scene, args.width, args.height)?;
    if let Some(m) = args.max_depth {
        scene.settings.max_depth = m;
    }
    if let Some(s) = args.shading {
        scene.settings.shading = match s {
            ShadingArg::Flat => Shading::Flat,
            ShadingArg::Gouraud => Shading::Gouraud,
            ShadingArg::Phong => Shading::Phong,
        };
    }
    // load_scene validated everything; only the settings changed since.
    scene::validate_settings(&scene, &args.scene)?;

    let mut trace = TraceOptions::from_scene(&scene);
    if let Some(spp) = args.spp {
        (trace.spp, trace.time_budget, trace.target_error) = (spp, None, None);
    }
    if let Some(t) = args.time {
        (trace.spp, trace.time_budget, trace.target_error) = (0, Some(t), None);
    }
    if let Some(e) = args.target_error {
        (trace.spp, trace.time_budget, trace.target_error) = (0, None, Some(e));
    }
    trace.threads = args.threads;
    trace.progress = !(args.no_progress || quiet);
    values::check_budget("compare", &trace)?;

    let reference = match &args.reference {
        Some(path) => Some(Reference {
            name: path.display().to_string(),
            image: read_image(path, Encoding::Linear)
                .with_context(|| format!("reading the reference {}", path.display()))?
                .color,
        }),
        None => None,
    };
    let opts = CompareOptions {
        raster: RasterOptions {
            device: args.device.clone(),
            ..RasterOptions::default()
        },
        trace,
        reference,
    };
    let c = compare::compare(&scene, &opts)?;
    let write = compare::WriteOptions {
        display: args.display.transform(),
        command_line: Some(compare::current_command_line()),
    };
    let wrote = c.write_with(&args.output, &write)?;
    if !quiet {
        let s = c.summary();
        let m = &s.local_vs_global;
        let f = &s.ambient_fit;
        let g = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.4}"));
        println!(
            "{}: local {:.2} s, global {:.1} spp in {:.2} s",
            s.scene, s.timings.local_s, s.global.spp_mean, s.global.time_s
        );
        println!(
            "local vs global: RMSE {:.4}, relMSE {:.4}, PSNR {:.2} dB, SSIM {:.4}, FLIP mean {:.4} (p99 {:.4})",
            m.rmse.all, m.relative_mse.all, m.psnr.all, m.ssim.all, m.flip_mean, m.flip_p99
        );
        println!(
            "fitted ambient ({}, {}, {}): RMSE {:.4} -> {:.4} (removes {:.1} % of the squared error); \
             shadowed {:.1} % of the surface",
            g(f.ambient[0]),
            g(f.ambient[1]),
            g(f.ambient[2]),
            f.rmse_before.all,
            f.rmse_after.all,
            100.0 * f.mse_reduction,
            100.0 * s.shadow.shadowed_fraction
        );
        println!(
            "wrote {} files into {} (open report.html)",
            wrote.len(),
            args.output.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}
