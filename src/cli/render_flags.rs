//! The render options that several commands share, each defined once and flattened into
//! `render`, `compare`, `check` and `bench` (the display options are in `display.rs`):
//! [`LocalFlags`] for the Vulkan renderer, [`PathFlags`] for how the path tracer traces and
//! [`SamplingFlags`] for how many samples it takes. [`apply`] puts the ones the scene file also
//! has into the scene, and [`trace_options`] turns flags and scene into the tracer's options, the
//! same way in every command.

use std::time::Duration;

use clap::Args;
use illum::raster::RasterOptions;
use illum::scene::{Scene, Shading};
use illum::trace::TraceOptions;

use super::choices::ShadingArg;
use super::values;

/// The local (Vulkan) renderer's options that every rendering command takes.
#[derive(Debug, Clone, Args)]
pub struct LocalFlags {
    /// Local: shading of objects without their own override [default: the scene's
    /// `shading`, gouraud unless it says].
    #[arg(long, value_enum, help_heading = "Local (Vulkan)")]
    pub shading: Option<ShadingArg>,
    /// Local: Vulkan device index or part of its name (see `illum devices`).
    #[arg(long, help_heading = "Local (Vulkan)")]
    pub device: Option<String>,
    /// Local: multisampling, 1, 4 or 8 samples per pixel.
    #[arg(long, default_value_t = 1, value_parser = parse_msaa, help_heading = "Local (Vulkan)")]
    pub msaa: u32,
    /// Local: enable the Khronos validation layer (on by default in debug builds).
    #[arg(long, help_heading = "Local (Vulkan)")]
    pub validate: bool,
}

impl LocalFlags {
    /// `base` with this device, multisampling and validation.
    pub fn raster_options(&self, base: RasterOptions) -> RasterOptions {
        RasterOptions {
            device: self.device.clone().or(base.device.clone()),
            msaa: self.msaa,
            validation: self.validate || base.validation,
            ..base
        }
    }

    /// The shading `--shading` asks for, if any.
    pub fn shading(&self) -> Option<Shading> {
        self.shading.map(|s| match s {
            ShadingArg::Flat => Shading::Flat,
            ShadingArg::Gouraud => Shading::Gouraud,
            ShadingArg::Phong => Shading::Phong,
        })
    }
}

/// How the path tracer traces each path: options of every command that path-traces.
#[derive(Debug, Clone, Args)]
pub struct PathFlags {
    /// Global: path segments from the camera, 1 = emitters only, 2 = direct lighting
    /// [default: the scene's `max_depth`, 8 unless it says].
    #[arg(long, value_parser = values::at_least_one(), help_heading = "Global (path tracer)")]
    pub max_depth: Option<u32>,
    /// Global: seed of the sample sequences [default: the scene's `seed`, 0 unless it says].
    #[arg(long, help_heading = "Global (path tracer)")]
    pub seed: Option<u64>,
    /// Global: worker threads, 1 to 4096 (default: every core; at most as many as there are
    /// cores run); the image does not depend on it.
    #[arg(long, value_parser = values::threads(), help_heading = "Global (path tracer)")]
    pub threads: Option<usize>,
}

/// How many samples the path tracer takes and where: options of the commands that render one
/// image with it (`render`, `compare`, `check`; `bench` sweeps the count itself).
#[derive(Debug, Clone, Args)]
pub struct SamplingFlags {
    /// Global: samples per pixel; 0 = until --time or --target-error [default: the scene's
    /// `spp`, 64 unless it says].
    #[arg(long, help_heading = "Global (path tracer)")]
    pub spp: Option<u32>,
    /// Global: stop after this long, e.g. 30s, 2m, 500ms.
    #[arg(long, value_parser = values::positive_duration, help_heading = "Global (path tracer)")]
    pub time: Option<Duration>,
    /// Global: stop when the relative standard error of the image mean falls below this.
    #[arg(long, value_parser = values::positive_f64, help_heading = "Global (path tracer)")]
    pub target_error: Option<f64>,
    /// Global: clamp each sample's largest channel to this (removes fireflies; biased).
    #[arg(long, value_parser = values::positive_f32, help_heading = "Global (path tracer)")]
    pub clamp_fireflies: Option<f32>,
    /// Global: stop sampling a pixel once its relative standard error is below this.
    #[arg(long, value_parser = values::positive_f32, help_heading = "Global (path tracer)")]
    pub adaptive: Option<f32>,
    /// Global: treat --spp as the image mean and give half of it to every pixel, the rest
    /// where the estimated error is largest (lower error for the same samples).
    #[arg(long, help_heading = "Global (path tracer)")]
    pub distribute: bool,
    /// Global: add the local model's ambient terms (a hybrid, non-physical view).
    #[arg(long, help_heading = "Global (path tracer)")]
    pub keep_ambient: bool,
    /// Global: no progress bar.
    #[arg(long, help_heading = "Global (path tracer)")]
    pub no_progress: bool,
}

/// Puts the flags that the scene file also has (`shading`, `max_depth`, `seed`) into the scene,
/// so that every backend, the reports and the EXR metadata see them; the caller validates the
/// settings afterwards.
pub fn apply(scene: &mut Scene, local: &LocalFlags, path: &PathFlags) {
    let s = &mut scene.settings;
    if let Some(shading) = local.shading() {
        s.shading = shading;
    }
    s.max_depth = path.max_depth.unwrap_or(s.max_depth);
    s.seed = path.seed.unwrap_or(s.seed);
}

/// The path tracer's options: the scene's (after [`apply`]), with the command line's on top.
/// A given `--spp`, `--time` or `--target-error` replaces the scene's of that kind; the render
/// stops at whichever limit it reaches first.
pub fn trace_options(
    scene: &Scene,
    path: &PathFlags,
    sampling: &SamplingFlags,
    quiet: bool,
) -> TraceOptions {
    let mut opts = TraceOptions::from_scene(scene);
    opts.spp = sampling.spp.unwrap_or(opts.spp);
    opts.time_budget = sampling.time.or(opts.time_budget);
    opts.target_error = sampling.target_error.or(opts.target_error);
    opts.threads = path.threads;
    opts.clamp = sampling.clamp_fireflies;
    opts.adaptive = sampling.adaptive;
    opts.distribute = sampling.distribute;
    opts.keep_ambient = sampling.keep_ambient;
    opts.progress = !(sampling.no_progress || quiet);
    opts
}

fn parse_msaa(s: &str) -> Result<u32, String> {
    match s {
        "1" => Ok(1),
        "4" => Ok(4),
        "8" => Ok(8),
        _ => Err(format!("`{s}` is not 1, 4 or 8")),
    }
}
