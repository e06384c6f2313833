//! `illum compare SCENE -o DIR`: render both ways, compare, write images, summary and report.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use illum::compare::{self, CompareOptions, Reference};
use illum::image::{Encoding, read_image};
use illum::raster::RasterOptions;
use illum::scene;

use super::render_flags::{self, LocalFlags, PathFlags, SamplingFlags};
use super::scene_flags::SetFlags;
use super::values;

#[derive(Debug, Args)]
#[command(after_help = "\
Examples:
  illum compare scenes/cbox-point.toml -o cmp
  # for looking: sRGB, one stop brighter
  illum compare scenes/cbox-area.toml -o cmp-srgb --encoding srgb --exposure 1
  illum compare scenes/spotlight.toml -o cmp-phong --shading phong --seed 7")]
pub struct CompareArgs {
    /// Scene file: .toml, .obj (+ .mtl), .gltf or .glb.
    pub scene: PathBuf,
    #[command(flatten)]
    pub set: SetFlags,
    /// Output directory (created if missing).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Also measure both renders against this image (.png read as stored, or .exr).
    #[arg(long)]
    pub reference: Option<PathBuf>,
    /// Image width (overrides the scene's; alone, the height keeps the scene's aspect ratio).
    #[arg(long, value_parser = values::image_side())]
    pub width: Option<u32>,
    /// Image height (overrides the scene's; alone, the width keeps the scene's aspect ratio).
    #[arg(long, value_parser = values::image_side())]
    pub height: Option<u32>,
    #[command(flatten)]
    pub local: LocalFlags,
    #[command(flatten)]
    pub path: PathFlags,
    #[command(flatten)]
    pub sampling: SamplingFlags,
    /// The render PNGs and the report's initial display (the report can switch it). The
    /// default is OpenGL's linear, clamped output, which compares with OpenGL directly.
    #[command(flatten)]
    pub display: super::display::DisplayArgs,
}

pub fn compare(args: &CompareArgs, quiet: bool) -> anyhow::Result<ExitCode> {
    let mut scene = args.set.load(Some("compare"), Some(&args.scene))?;
    values::apply_size("compare", &mut scene, args.width, args.height)?;
    render_flags::apply(&mut scene, &args.local, &args.path);
    // The loader validated everything; only the settings changed since.
    scene::validate_settings(&scene, &args.scene)?;
    let trace = render_flags::trace_options(&scene, &args.path, &args.sampling, quiet);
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
        raster: args.local.raster_options(RasterOptions::default()),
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
