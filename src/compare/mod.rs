//! Local against global: render a scene both ways and measure, picture and explain the
//! difference (`illum compare`).
//!
//! [`compare`] renders the local model (four HDR/clamped variants, see [`local_parts`]) and the
//! path tracer, and computes: the metrics between the two (and against an optional reference),
//! the signed difference and FLIP maps, the parts of each model (the tracer's direct and
//! indirect layers; the local model's diffuse + specular + emission and ambient parts), the
//! [`ShadowMask`] and the [`AmbientFit`]. [`Comparison::write`] puts images, `summary.json` and a
//! self-contained `report.html` into a directory.
//!
//! The metrics compare the *unclamped* local image (`local.exr`) with the global one
//! (`global.exr`), both linear; FLIP looks at both through the PNG display transform, so it
//! sees the clamp a display applies. `local.png` is the render as OpenGL shows it (clamped per
//! vertex with Gouraud shading).

mod ambient_fit;
mod colorbar;
pub mod local_parts;
mod output;
mod report;
mod shadow;
mod summary;

#[cfg(test)]
mod shadow_tests;

use std::path::PathBuf;
use std::time::{Duration, Instant};

pub use ambient_fit::{AmbientFit, fit_ambient};
pub use colorbar::{Tick, with_colorbar};
pub use local_parts::LocalParts;
pub use report::{WriteOptions, current_command_line};
pub use shadow::{ShadowMask, shadow_mask};
pub use summary::{MetricsSummary, Summary};

use crate::image::metrics::{self, Flip, FlipOptions, MetricError, Metrics};
use crate::image::{Image, ImageError, Rendered};
use crate::raster::{RasterError, RasterOptions};
use crate::scene::Scene;
use crate::trace::{self, TraceError, TraceOptions, TraceStats};

/// How to compare. Image size and shading come from `scene.settings` (set them before). The
/// default renders locally with [`RasterOptions::default`] and globally with
/// [`TraceOptions::default`] (the built-in 64 spp); [`CompareOptions::from_scene`] takes the
/// path tracer's settings from the scene.
#[derive(Debug, Clone, Default)]
pub struct CompareOptions {
    /// Device, MSAA and validation of the local renders; `clamp` and `aovs` are ignored.
    pub raster: RasterOptions,
    /// How long the path tracer runs (spp, time or target error) and how.
    pub trace: TraceOptions,
    /// An image both renders are also measured against.
    pub reference: Option<Reference>,
}

impl CompareOptions {
    /// Default local options and the scene's path tracer settings ([`TraceOptions::from_scene`]).
    pub fn from_scene(scene: &Scene) -> Self {
        Self {
            trace: TraceOptions::from_scene(scene),
            ..Self::default()
        }
    }
}

/// A reference image and where it came from (shown in the report).
#[derive(Debug, Clone)]
pub struct Reference {
    pub name: String,
    pub image: Image,
}

#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    #[error("local renderer (Vulkan): {0}")]
    Raster(#[from] RasterError),
    #[error("global renderer (path tracer): {0}")]
    Trace(#[from] TraceError),
    #[error("{0}")]
    Image(#[from] ImageError),
    #[error("metrics: {0}")]
    Metric(#[from] MetricError),
    #[error("reference {name}: {message}")]
    Reference { name: String, message: String },
    #[error("{path}: {action}: {source}")]
    Io {
        path: PathBuf,
        action: &'static str,
        #[source]
        source: std::io::Error,
    },
    #[error("path tracer output lacks the `{0}` layer")]
    MissingLayer(&'static str),
}

/// Everything [`compare`] computed.
#[derive(Debug, Clone)]
pub struct Comparison {
    pub scene: Scene,
    pub local: LocalParts,
    /// The path tracer's output with its AOV layers.
    pub global: Rendered,
    pub global_stats: TraceStats,
    /// The path tracer's seed (for the report's "reproduce" block).
    pub seed: u64,
    pub global_direct: Image,
    pub global_indirect: Image,
    /// Local (HDR) against global.
    pub metrics: Metrics,
    pub flip: Flip,
    /// `signed_difference(local, global)` and the luminance difference at full colour (the 99th
    /// percentile of the absolute difference; larger ones saturate).
    pub difference: Image,
    pub difference_scale: f64,
    pub fit: AmbientFit,
    /// `L₀ + g·a` with the fitted ambient.
    pub fitted: Image,
    pub shadow: ShadowMask,
    /// Local and global each against the reference.
    pub reference: Option<(String, Metrics, Metrics)>,
    pub timings: Timings,
}

#[derive(Debug, Clone, Copy, Default)]
pub struct Timings {
    pub local: Duration,
    pub global: Duration,
    pub shadow: Duration,
    pub metrics: Duration,
    pub total: Duration,
}

/// The scale of the difference picture: the 99th percentile of `|Y(test) − Y(reference)|`, so
/// that a few very bright pixels (a light seen directly) do not leave the rest black; larger
/// differences saturate. Falls back to the largest difference when the percentile is 0.
fn robust_scale(test: &Image, reference: &Image) -> Result<f64, MetricError> {
    metrics::check_pair(test, reference)?;
    let w = metrics::LUMINANCE_WEIGHTS;
    let y = |p: &glam::Vec4| (0..3).map(|c| p[c] as f64 * w[c]).sum::<f64>();
    let mut d: Vec<f64> = test
        .pixels
        .iter()
        .zip(&reference.pixels)
        .map(|(a, b)| (y(a) - y(b)).abs())
        .filter(|v| v.is_finite())
        .collect();
    if d.is_empty() {
        return Ok(0.0);
    }
    d.sort_by(f64::total_cmp);
    let p99 = d[((0.99 * d.len() as f64).ceil() as usize).clamp(1, d.len()) - 1];
    Ok(if p99 > 0.0 { p99 } else { d[d.len() - 1] })
}

/// Renders `scene` locally and globally and compares the two.
pub fn compare(scene: &Scene, opts: &CompareOptions) -> Result<Comparison, CompareError> {
    let start = Instant::now();
    let (w, h) = (scene.settings.width, scene.settings.height);
    if let Some(r) = &opts.reference
        && (r.image.width, r.image.height) != (w, h)
    {
        return Err(CompareError::Reference {
            name: r.name.clone(),
            message: format!(
                "is {}x{} but the scene renders at {w}x{h} (use --width/--height)",
                r.image.width, r.image.height
            ),
        });
    }
    let local = local_parts::render_local_parts(scene, &opts.raster)?;
    let local_time = start.elapsed();

    let t = Instant::now();
    let out = trace::render(scene, &opts.trace)?;
    let global_time = t.elapsed();
    let layer = |name: &'static str| -> Result<Image, CompareError> {
        let l = out
            .rendered
            .layers
            .iter()
            .find(|l| l.name == name && l.channels.len() == 3)
            .ok_or(CompareError::MissingLayer(name))?;
        Ok(Image {
            width: w,
            height: h,
            pixels: l
                .data
                .chunks_exact(3)
                .map(|c| glam::Vec4::new(c[0], c[1], c[2], 1.0))
                .collect(),
        })
    };
    let global_direct = layer("direct")?;
    let global_indirect = layer("indirect")?;

    let t = Instant::now();
    let shadow = shadow_mask(scene);
    let shadow_time = t.elapsed();

    let t = Instant::now();
    let g = &out.rendered.color;
    let metrics = metrics::compare(&local.hdr, g)?;
    let flip = metrics::flip(&local.hdr, g, &FlipOptions::default())?;
    let difference_scale = robust_scale(&local.hdr, g)?;
    let (difference, difference_scale) =
        metrics::signed_difference(&local.hdr, g, Some(difference_scale))?;
    let scene_ambient = scene.light_model.ambient.as_dvec3().to_array();
    let (fit, fitted) = fit_ambient(&local.hdr, scene_ambient, &local.probe, g)?;
    let reference = match &opts.reference {
        Some(r) => Some((
            r.name.clone(),
            metrics::compare(&local.hdr, &r.image)?,
            metrics::compare(g, &r.image)?,
        )),
        None => None,
    };
    let metrics_time = t.elapsed();

    Ok(Comparison {
        scene: scene.clone(),
        local,
        global: out.rendered,
        global_stats: out.stats,
        seed: opts.trace.seed,
        global_direct,
        global_indirect,
        metrics,
        flip,
        difference,
        difference_scale,
        fit,
        fitted,
        shadow,
        reference,
        timings: Timings {
            local: local_time,
            global: global_time,
            shadow: shadow_time,
            metrics: metrics_time,
            total: start.elapsed(),
        },
    })
}
