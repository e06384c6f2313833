//! `illum render --samples A..B / --tile I/N` (one shard into a partial EXR) and
//! `illum merge PARTS... -o OUT` (the one-machine image from the parts).

use std::path::Path;
use std::process::ExitCode;

use anyhow::Context;
use clap::error::ErrorKind;
use glam::Mat4;
use illum::image::{CameraMatrices, ExrMetadata, ExrOptions, FileFormat, PngOptions, SppRange};
use illum::scene::Scene;
use illum::shard::{self, ShardHeader, tile_rows};
use illum::trace::{self, ShardSpec, TraceOptions};

use super::args::{MergeArgs, RenderArgs};
use super::choices::Mode;
use super::output::{report, write};
use super::values::usage_error;

fn refuse(message: String) -> anyhow::Error {
    usage_error(Some("render"), ErrorKind::ArgumentConflict, message).into()
}

/// Renders the shard `args` names into its partial EXR, `output`.
pub fn render_shard(
    args: &RenderArgs,
    scene: &Scene,
    mut opts: TraceOptions,
    output: Option<&Path>,
    quiet: bool,
) -> anyhow::Result<ExitCode> {
    let what = if args.samples.is_some() {
        "--samples"
    } else {
        "--tile"
    };
    if args.mode == Mode::Local {
        return Err(refuse(format!(
            "{what} shards the path tracer: not with --mode local"
        )));
    }
    let conflicts = [
        ("--time", args.sampling.time.is_some()),
        ("--target-error", args.sampling.target_error.is_some()),
        ("--adaptive", args.sampling.adaptive.is_some()),
        ("--distribute", args.sampling.distribute),
    ];
    if let Some((flag, _)) = conflicts.iter().find(|(_, on)| *on) {
        return Err(refuse(format!(
            "{what} renders a fixed part of the samples and cannot be used with {flag}"
        )));
    }
    if opts.time_budget.is_some() || opts.target_error.is_some() {
        return Err(refuse(format!(
            "{what}: the scene sets a time budget or target error; a shard needs a fixed \
             sample count (give --spp)"
        )));
    }
    if opts.spp == 0 {
        return Err(refuse(format!("{what} needs a sample count: give --spp")));
    }
    let n = opts.spp;
    let samples = args.samples.unwrap_or((0, n));
    if samples.1 > n {
        return Err(refuse(format!(
            "--samples {}..{} goes past the {n} samples per pixel of the render (--spp)",
            samples.0, samples.1
        )));
    }
    if !samples.0.is_multiple_of(8) || (!samples.1.is_multiple_of(8) && samples.1 != n) {
        return Err(refuse(format!(
            "--samples {}..{}: both ends must be multiples of 8 (the end may be the spp, \
             {n}), as samples are traced in aligned packets of eight",
            samples.0, samples.1
        )));
    }
    let tile = args.tile.unwrap_or((0, 1));
    let h = scene.settings.height;
    if tile.1 > h {
        return Err(refuse(format!(
            "--tile {}/{}: more tiles than the image's {h} rows",
            tile.0, tile.1
        )));
    }
    let output = output
        .map(Path::to_path_buf)
        .ok_or_else(|| refuse(format!("{what} writes a partial EXR: give -o PART.exr")))?;
    if FileFormat::from_path(&output)? != FileFormat::Exr {
        return Err(refuse(format!(
            "{what} writes a partial EXR, not {}",
            output.display()
        )));
    }
    opts.progress = false;
    opts.layers = true;
    let spec = ShardSpec {
        samples,
        rows: tile_rows(tile.0, tile.1, h),
    };
    let out = trace::render_shard(scene, &opts, &spec).context("global renderer (path tracer)")?;
    let mut header = ShardHeader::new(scene, &opts, samples, tile, out.lanes);
    header.seconds = out.time.as_secs_f64();
    if let Some(dir) = output.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    shard::write_partial(&output, &header, &out)?;
    if !quiet {
        eprintln!(
            "shard: samples {}..{} of {n}, tile {}/{}, in {:.3} s (scene and BVH {:.3} s), \
             {:.2} Mrays/s",
            samples.0,
            samples.1,
            tile.0,
            tile.1,
            out.time.as_secs_f64(),
            out.setup_time.as_secs_f64(),
            out.rays as f64 / (out.time - out.setup_time).as_secs_f64().max(1e-9) / 1e6
        );
    }
    report(&[output], quiet);
    Ok(ExitCode::SUCCESS)
}

/// `illum merge`.
pub fn merge(args: &MergeArgs, quiet: bool) -> anyhow::Result<ExitCode> {
    let format = FileFormat::from_path(&args.output)?;
    let start = std::time::Instant::now();
    let merged = shard::merge(&args.parts, format == FileFormat::Exr)?;
    log::info!(
        "merged {} parts in {:.3} s",
        args.parts.len(),
        start.elapsed().as_secs_f64()
    );
    let h = &merged.header;
    let metadata = ExrMetadata {
        scene: Some(h.scene_name.clone()),
        camera: Some(CameraMatrices {
            view: Mat4::from_cols_array(&h.view),
            projection: Mat4::from_cols_array(&h.projection),
        }),
        renderer: Some("global".into()),
        seed: Some(h.seed),
        spp: Some(SppRange {
            min: merged.spp.0,
            mean: merged.spp.1,
            max: merged.spp.2,
        }),
        render_seconds: Some(merged.seconds),
        ..ExrMetadata::for_this_process()
    };
    let exr = ExrOptions {
        alpha: true,
        metadata,
        ..ExrOptions::default()
    };
    write(&args.output, &merged.rendered, &PngOptions::default(), &exr)?;
    report(std::slice::from_ref(&args.output), quiet);
    Ok(ExitCode::SUCCESS)
}
