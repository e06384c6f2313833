//! `summary.json`: every number of a comparison, for machines. Non-finite values (a PSNR of
//! identical images) are written as `null`, as JSON has no infinity.

use serde::{Serialize, Serializer};

use super::AmbientFit;
use crate::image::metrics::{Metrics, PerChannel};
use crate::scene::Shading;

/// Serialises a [`PerChannel`] as `{ "r", "g", "b", "all" }`.
pub fn per_channel<S: Serializer>(v: &PerChannel, s: S) -> Result<S::Ok, S::Error> {
    #[derive(Serialize)]
    struct Channels {
        r: f64,
        g: f64,
        b: f64,
        all: f64,
    }
    Channels {
        r: v.r,
        g: v.g,
        b: v.b,
        all: v.all,
    }
    .serialize(s)
}

/// [`Metrics`] of a test image against a reference, named in `test` and `reference`.
#[derive(Debug, Clone, Serialize)]
pub struct MetricsSummary {
    pub test: String,
    pub reference: String,
    #[serde(serialize_with = "per_channel")]
    pub rmse: PerChannel,
    #[serde(serialize_with = "per_channel")]
    pub relative_mse: PerChannel,
    /// dB, peak 1.
    #[serde(serialize_with = "per_channel")]
    pub psnr: PerChannel,
    #[serde(serialize_with = "per_channel")]
    pub ssim: PerChannel,
    pub flip_mean: f64,
    pub flip_p50: f64,
    pub flip_p90: f64,
    pub flip_p99: f64,
    /// Per-channel means; `all` is the mean luminance.
    #[serde(serialize_with = "per_channel")]
    pub mean_test: PerChannel,
    #[serde(serialize_with = "per_channel")]
    pub mean_reference: PerChannel,
}

impl MetricsSummary {
    pub fn new(test: &str, reference: &str, m: &Metrics) -> Self {
        Self {
            test: test.into(),
            reference: reference.into(),
            rmse: m.rmse,
            relative_mse: m.relative_mse,
            psnr: m.psnr,
            ssim: m.ssim,
            flip_mean: m.flip_mean,
            flip_p50: m.flip_p50,
            flip_p90: m.flip_p90,
            flip_p99: m.flip_p99,
            mean_test: m.mean_test,
            mean_reference: m.mean_reference,
        }
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct LocalSummary {
    pub shading: Shading,
    pub scene_ambient: [f32; 3],
    /// The clamped render alone, device set-up included.
    pub time_s: f64,
    /// All four local renders (clamped, HDR, direct, ambient probe).
    pub all_renders_s: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct GlobalSummary {
    pub spp_mean: f64,
    pub spp_min: u32,
    pub spp_max: u32,
    pub max_depth: u32,
    /// Seed of the path tracer's sample sequences.
    pub seed: u64,
    pub time_s: f64,
    pub rays_per_s: f64,
    /// Relative standard error of the image's mean luminance.
    pub rel_error: f64,
    pub stop: String,
}

/// Mean luminance of each part image.
#[derive(Debug, Clone, Serialize)]
pub struct PartsSummary {
    pub local_direct: f64,
    pub local_ambient: f64,
    pub global_direct: f64,
    pub global_indirect: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct ShadowSummary {
    /// Lights the mask tested; 0 means the mask does not apply (no OpenGL light to block).
    pub lights: usize,
    pub surface_pixels: usize,
    pub shadowed_pixels: usize,
    /// `shadowed_pixels / surface_pixels` (0 without surface).
    pub shadowed_fraction: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct ReferenceSummary {
    pub file: String,
    pub local: MetricsSummary,
    pub global: MetricsSummary,
}

#[derive(Debug, Clone, Serialize)]
pub struct Timings {
    pub local_s: f64,
    pub global_s: f64,
    pub shadow_s: f64,
    pub metrics_s: f64,
    pub total_s: f64,
}

/// The whole of `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub scene: String,
    pub width: u32,
    pub height: u32,
    pub local: LocalSummary,
    pub global: GlobalSummary,
    /// The local (HDR) image against the global one.
    pub local_vs_global: MetricsSummary,
    pub reference: Option<ReferenceSummary>,
    pub ambient_fit: AmbientFit,
    pub parts: PartsSummary,
    pub shadow: ShadowSummary,
    /// Luminance difference shown at full red / blue in `difference.png`.
    pub difference_scale: f64,
    pub timings: Timings,
}
