//! Headless image tests of whole scenes (`illum check`, and the gallery tests): render a scene
//! locally or globally and compare the render with a reference through [`crate::testing`].
//!
//! The path tracer's `variance` layer holds the variance *of each pixel's mean*; the statistical
//! test reads the variance *of one sample* (see [`crate::testing::VARIANCE_LAYER`]), so
//! [`render`] converts it (× the pixel's sample count) before testing or blessing.

use std::path::Path;

use crate::image::{Layer, Rendered};
use crate::raster::{self, RasterError, RasterOptions};
use crate::scene::Scene;
use crate::testing::{self, Check, ImageTestError, Outcome, SAMPLES_LAYER, VARIANCE_LAYER};
use crate::trace::{self, TraceError, TraceOptions};

/// Which renderer a check exercises.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// The local model on Vulkan (deterministic: a metric and a threshold).
    Local,
    /// The path tracer (noisy: usually the statistical test).
    Global,
}

#[derive(Debug, thiserror::Error)]
pub enum CheckError {
    #[error("local renderer: {0}")]
    Raster(#[from] RasterError),
    #[error("path tracer: {0}")]
    Trace(#[from] TraceError),
    #[error(transparent)]
    Test(#[from] ImageTestError),
    #[error("the statistical test needs path-traced output (mode global)")]
    StatisticalNeedsGlobal,
}

/// Renders `scene` for a check. Global renders carry per-sample variance (see the module doc).
pub fn render(
    scene: &Scene,
    mode: Mode,
    raster_options: &RasterOptions,
    trace_options: &TraceOptions,
) -> Result<Rendered, CheckError> {
    Ok(match mode {
        Mode::Local => raster::render(scene, raster_options)?,
        Mode::Global => per_sample_variance(trace::render(scene, trace_options)?.rendered),
    })
}

/// Replaces a `variance` layer of pixel means by the variance of one sample (× `samples`).
/// Renders without both layers are returned unchanged.
pub fn per_sample_variance(mut rendered: Rendered) -> Rendered {
    let Some(samples) = rendered
        .layers
        .iter()
        .find(|l| l.name == SAMPLES_LAYER && l.channels.len() == 1)
        .map(|l| l.data.clone())
    else {
        return rendered;
    };
    if let Some(variance) = rendered
        .layers
        .iter_mut()
        .find(|l: &&mut Layer| l.name == VARIANCE_LAYER && l.channels.len() == 3)
        && variance.data.len() == 3 * samples.len()
    {
        for (v, n) in variance.data.chunks_exact_mut(3).zip(&samples) {
            for x in v {
                *x *= n;
            }
        }
    }
    rendered
}

/// Compares `rendered` with `reference`. When the check blesses (update), the new reference is
/// then checked against the render it came from, so the `-actual` and `-difference` pictures
/// are written every time the check asks for them.
pub fn compare(
    rendered: &Rendered,
    reference: &Path,
    check: &Check,
) -> Result<Outcome, CheckError> {
    let outcome = testing::check(rendered, reference, check)?;
    let blessing = match check {
        Check::Metric(o) => o.update,
        Check::Statistical(o) => o.update,
    };
    if !blessing {
        return Ok(outcome);
    }
    let recheck = match check.clone() {
        Check::Metric(o) => Check::Metric(testing::CheckOptions { update: false, ..o }),
        Check::Statistical(o) => {
            Check::Statistical(testing::StatisticalOptions { update: false, ..o })
        }
    };
    testing::check(rendered, reference, &recheck)?;
    Ok(outcome)
}

/// Renders `scene` in `mode` and compares it with `reference`: what `illum check` does.
pub fn check_scene(
    scene: &Scene,
    mode: Mode,
    reference: &Path,
    check: &Check,
    raster_options: &RasterOptions,
    trace_options: &TraceOptions,
) -> Result<Outcome, CheckError> {
    if matches!(check, Check::Statistical(_)) && mode != Mode::Global {
        return Err(CheckError::StatisticalNeedsGlobal);
    }
    let rendered = render(scene, mode, raster_options, trace_options)?;
    compare(&rendered, reference, check)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::image::Image;
    use glam::Vec4;

    #[test]
    fn variance_of_the_mean_becomes_per_sample() {
        let rendered = Rendered {
            color: Image::new(2, 1, Vec4::ONE),
            layers: testing::statistics_layers(
                &[glam::Vec3::splat(0.5), glam::Vec3::new(1.0, 2.0, 3.0)],
                &[4.0, 10.0],
            )
            .to_vec(),
        };
        let out = per_sample_variance(rendered);
        let v = &out
            .layers
            .iter()
            .find(|l| l.name == VARIANCE_LAYER)
            .unwrap()
            .data;
        assert_eq!(v, &[2.0, 2.0, 2.0, 10.0, 20.0, 30.0]);
    }

    #[test]
    fn statistical_check_of_a_local_render_is_refused() {
        let scene = crate::scene::default_scene();
        let err = check_scene(
            &scene,
            Mode::Local,
            Path::new("r.exr"),
            &Check::Statistical(testing::StatisticalOptions::default()),
            &RasterOptions::default(),
            &TraceOptions::from_scene(&scene),
        )
        .unwrap_err();
        assert!(matches!(err, CheckError::StatisticalNeedsGlobal));
    }
}
