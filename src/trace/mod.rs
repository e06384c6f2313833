//! Global illumination: a CPU path tracer over a BVH that obvhs builds and `wide` lays out as
//! 8-wide SIMD nodes (the only module that imports obvhs). It reads the same [`Scene`] as the
//! raster path, with the physical reading of OpenGL's lights and materials written down in
//! `docs/conventions.md`.
//!
//! - `accel`: the acceleration structure, which knows nothing of paths: the BVH build, its
//!   8-wide nodes, single-ray and packet traversals, small scenes without a tree, and the
//!   watertight triangle tests.
//! - `simd`: eight-lane AVX types shared by the packets and the lanes.
//! - `shape`: the triangles in BVH order and their BVH, which [`GeometryCache`] keeps for the
//!   next render of the same meshes and transforms ([`render_cached`]).
//! - At the top, the integrator: `integrator` (one path at a time) and `lanes` (eight in SIMD
//!   lanes, on top of it), chosen between by `paths`; `geometry` (materials over a shape), `bsdf`, `lights`, `texture`,
//!   `cutout`, `emission`, `uvs`, `sampler` and `camera` feed them; `render` runs the passes into the `film`, `shard` and
//!   `sums` split and merge them, and `allocate`, `memory` and `progress` plan and report.
//!
//! ```no_run
//! # fn main() -> Result<(), illum::trace::TraceError> {
//! let scene = illum::scene::default_scene();
//! let mut opts = illum::trace::TraceOptions::from_scene(&scene);
//! opts.spp = 16;
//! let out = illum::trace::render(&scene, &opts)?;
//! println!("{} spp in {:?}", out.stats.spp_mean, out.stats.time);
//! # Ok(()) }
//! ```

mod accel;
mod allocate;
mod bsdf;
mod camera;
mod cutout;
mod emission;
mod film;
mod geometry;
mod integrator;
#[cfg(target_arch = "x86_64")]
mod lanes;
mod lights;
mod memory;
mod once;
mod pass;
mod paths;
mod progress;
mod render;
mod sampler;
mod shape;
mod shard;
#[cfg(target_arch = "x86_64")]
mod simd;
mod sums;
mod texture;
mod uvs;
mod vertex_color;

use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

pub use accel::{Accel, Hit};
pub use render::{render, render_cached};
pub use shape::GeometryCache;
pub use shard::{ShardOutput, ShardSpec, render_shard, rendered_from_sums};
pub use sums::{Span, Sums, canonical_spans, rebuild};

use crate::image::{Image, Rendered};
use crate::scene::{RenderSettings, Scene};

/// How long and how to render. [`TraceOptions::from_scene`] takes the defaults from
/// `scene.settings`; rendering stops at the first of `spp`, `time_budget`, `target_error`,
/// cancellation, or every pixel converged (with `adaptive`).
#[derive(Debug, Clone)]
pub struct TraceOptions {
    /// Samples per pixel to stop at; 0 = no limit (then a time budget or target error is needed).
    pub spp: u32,
    pub time_budget: Option<Duration>,
    /// Stop when the estimated relative standard error of the image mean falls below this.
    pub target_error: Option<f64>,
    /// Worker threads; `None` uses every core. More than the cores available are not started
    /// (they would only slow the BVH build); a log line says so.
    pub threads: Option<usize>,
    pub seed: u64,
    /// Path segments from the camera: 1 = emitters seen directly, 2 = direct lighting only.
    pub max_depth: u32,
    /// Show an indicatif progress bar on stderr.
    pub progress: bool,
    /// Clamp each sample's largest channel to this (biased; off by default).
    pub clamp: Option<f32>,
    /// Add the local model's ambient terms at the first vertex (a hybrid, non-physical view).
    pub keep_ambient: bool,
    /// Set from another thread (Ctrl-C) to stop: workers finish the eight-sample packet they
    /// are on and the render returns what it has, each pixel's mean over its own count (the
    /// `samples` layer), every pixel holding a contiguous prefix of its sample indices.
    pub cancel: Option<Arc<AtomicBool>>,
    /// Adaptive sampling: a pixel stops being sampled once the standard error of its mean
    /// luminance is below this fraction of its mean (checked from 16 samples on).
    pub adaptive: Option<f32>,
    /// Error-driven allocation: `spp` becomes the mean over the image. Every pixel first gets
    /// half (a power of two); the rest go where the estimated error is largest, in proportion
    /// to each pixel's standard deviation (Neyman allocation), up to 16 times the first half.
    pub distribute: bool,
    /// Trace eight paths of a pixel at once in SIMD lanes where the scene and CPU allow it
    /// (Lambertian surfaces, emissive triangles as the only lights, AVX2). The image is the
    /// same up to rounding; `false` forces one path at a time (for comparison).
    pub lanes: bool,
    /// Return the AOV layers (direct, indirect, albedo, normal, depth, variance, samples).
    /// Without them the film keeps 40 bytes a pixel instead of 120: turn this off when only
    /// colour and alpha will be used (a PNG).
    pub layers: bool,
    /// What a cancelled render returns: the image it has (true, the default: what Ctrl-C
    /// wants), or [`TraceError::Cancelled`] at once, without turning the film into an image
    /// (the viewer, which never shows a cancelled stage).
    pub image_if_cancelled: bool,
}

impl Default for TraceOptions {
    /// The built-in render settings ([`RenderSettings::default`]: 64 spp, depth 8, seed 0);
    /// [`TraceOptions::from_scene`] takes a scene file's instead.
    fn default() -> Self {
        Self::from_settings(&RenderSettings::default())
    }
}

impl TraceOptions {
    /// The scene's render settings: spp, time budget, target error, seed and depth.
    pub fn from_scene(scene: &Scene) -> Self {
        Self::from_settings(&scene.settings)
    }

    fn from_settings(s: &RenderSettings) -> Self {
        Self {
            spp: s.samples_per_pixel,
            // A budget beyond what a Duration holds is no budget at all.
            time_budget: s
                .time_budget_s
                .map(|t| Duration::try_from_secs_f64(t).unwrap_or(Duration::MAX)),
            target_error: s.target_error,
            threads: None,
            seed: s.seed,
            max_depth: s.max_depth,
            progress: false,
            clamp: None,
            keep_ambient: false,
            cancel: None,
            adaptive: None,
            distribute: false,
            lanes: true,
            layers: true,
            image_if_cancelled: true,
        }
    }
}

/// Why rendering stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    Spp,
    TimeBudget,
    TargetError,
    Cancelled,
    Converged,
}

impl StopReason {
    /// In words, for a summary: `reached 64 spp` (given the budget `spp`), `time budget`,
    /// `target error`, `interrupted`, `every pixel converged`.
    pub fn words(self, spp: u32) -> String {
        match self {
            StopReason::Spp => format!("reached {spp} spp"),
            StopReason::TimeBudget => "time budget".into(),
            StopReason::TargetError => "target error".into(),
            StopReason::Cancelled => "interrupted".into(),
            StopReason::Converged => "every pixel converged".into(),
        }
    }
}

impl TraceStats {
    /// Samples per pixel in words: `64 spp` when every pixel has the same whole count,
    /// `37.5 spp (min 16, max 64)` otherwise.
    pub fn spp_words(&self) -> String {
        spp_words(self.spp_min, self.spp_mean, self.spp_max)
    }
}

/// [`TraceStats::spp_words`] from the three numbers (as a summary file keeps them).
pub fn spp_words(min: u32, mean: f64, max: u32) -> String {
    if min == max {
        format!("{min} spp")
    } else {
        format!("{mean:.1} spp (min {min}, max {max})")
    }
}

#[derive(Debug, Clone)]
pub struct TraceStats {
    pub spp_min: u32,
    pub spp_max: u32,
    pub spp_mean: f64,
    pub passes: u32,
    /// Wall time of the whole render, BVH build included.
    pub time: Duration,
    /// Time this render spent building the BVH (zero when [`render_cached`] reused one).
    pub build_time: Duration,
    /// From the start to the first pass: the BVH when built, the materials and the lights.
    pub setup_time: Duration,
    /// The passes alone (what follows them, until [`Self::time`], is the film's conversion
    /// to an image).
    pub trace_time: Duration,
    pub triangles: usize,
    pub bvh_bytes: usize,
    pub rays: u64,
    pub rays_per_s: f64,
    pub paths: u64,
    /// Samples that were NaN or infinite and were dropped.
    pub dropped_samples: u64,
    /// Estimated relative standard error of the image's mean luminance.
    pub rel_error: f64,
    pub stop: StopReason,
    /// Whether paths ran eight at a time in SIMD lanes ([`TraceOptions::lanes`]).
    pub lanes: bool,
}

/// What [`render`] returns: the image with its AOV layers (when
/// [`TraceOptions::layers`]) and how the render went, shaped as the local renderer's
/// [`LocalRender`](crate::raster::LocalRender) is.
#[derive(Debug, Clone)]
pub struct GlobalRender {
    pub rendered: Rendered,
    pub stats: TraceStats,
}

impl AsRef<Rendered> for GlobalRender {
    fn as_ref(&self) -> &Rendered {
        &self.rendered
    }
}

impl AsRef<Image> for GlobalRender {
    fn as_ref(&self) -> &Image {
        &self.rendered.color
    }
}

#[derive(Debug, thiserror::Error)]
pub enum TraceError {
    #[error("path tracer option `{option}`: {message}")]
    Invalid {
        option: &'static str,
        message: String,
    },
    #[error("object '{object}': {message}")]
    Geometry { object: String, message: String },
    /// The render needs more memory than this process can have.
    #[error("not enough memory: {message}")]
    Memory { message: String },
    /// Cancelled, with [`TraceOptions::image_if_cancelled`] off: no image.
    #[error("the render was cancelled")]
    Cancelled,
    #[error("path tracer thread pool: {0}")]
    ThreadPool(#[from] rayon::ThreadPoolBuildError),
}
