//! Headless image tests of whole scenes (`illum check`, and the gallery tests): render a scene
//! locally or globally and compare the render with a reference through [`crate::testing`].

use std::path::Path;

use crate::image::Rendered;
use crate::raster::{self, RasterError, RasterOptions};
use crate::scene::Scene;
use crate::testing::{self, Check, ImageTestError, Outcome};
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

/// Renders `scene` for a check. Global renders carry the `variance` (of one sample) and
/// `samples` layers that the statistical test reads.
pub fn render(
    scene: &Scene,
    mode: Mode,
    raster_options: &RasterOptions,
    trace_options: &TraceOptions,
) -> Result<Rendered, CheckError> {
    Ok(match mode {
        Mode::Local => raster::render(scene, raster_options)?,
        Mode::Global => trace::render(scene, trace_options)?.rendered,
    })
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
