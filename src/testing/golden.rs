//! Deterministic golden-image comparison: one metric against one threshold.

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use glam::Vec4;

use super::artifacts::{ArtifactPaths, create_parent, test_name};
use super::{ImageTestError, update_requested};
use crate::image::metrics::{FlipOptions, flip, flip_heatmap, relative_mse, rmse};
use crate::image::{
    DisplayTransform, ExrOptions, FileFormat, Image, PngOptions, Rendered, Tonemap, read_image,
    write_image,
};

/// What a deterministic check measures. Smaller is better for all of them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    /// Mean FLIP error (perceptual, in [0, 1]).
    FlipMean,
    /// 99th percentile of the FLIP error: catches small, strong changes the mean dilutes.
    FlipP99,
    /// RMSE over R, G, B.
    Rmse,
    /// Relative MSE (pbrt's, ε = 0.01).
    RelMse,
}

impl FromStr for Metric {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "flip-mean" => Ok(Metric::FlipMean),
            "flip-p99" => Ok(Metric::FlipP99),
            "rmse" => Ok(Metric::Rmse),
            "relmse" => Ok(Metric::RelMse),
            _ => Err(format!(
                "unknown metric `{s}` (expected flip-mean, flip-p99, rmse or relmse)"
            )),
        }
    }
}

impl fmt::Display for Metric {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Metric::FlipMean => "flip-mean",
            Metric::FlipP99 => "flip-p99",
            Metric::Rmse => "rmse",
            Metric::RelMse => "relmse",
        })
    }
}

/// When to write `<name>-actual.png` and `<name>-difference.png`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Artifacts {
    /// Only when the check fails (for `cargo test`).
    #[default]
    OnFailure,
    /// Every time (for `illum check`).
    Always,
    Never,
}

/// Settings of a deterministic check.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckOptions {
    pub metric: Metric,
    /// Passes when the metric is ≤ this (NaN never passes).
    pub threshold: f64,
    /// Where the pictures go; `None` puts them beside the reference. Created if missing.
    pub output_dir: Option<PathBuf>,
    /// Write the render as the new reference (creating its directory) instead of comparing.
    pub update: bool,
    pub artifacts: Artifacts,
    /// How `-actual.png` and a PNG reference are written, and how a PNG reference is decoded
    /// (its `encoding`). Also FLIP's display transform for EXR references.
    pub png: PngOptions,
}

impl Default for CheckOptions {
    /// FLIP mean ≤ 0.01 (far under what a one-pixel shift of an edge costs), otherwise as
    /// [`CheckOptions::new`].
    fn default() -> Self {
        Self::new(Metric::FlipMean, 0.01)
    }
}

impl CheckOptions {
    /// The given metric and threshold, update from `ILLUM_UPDATE_REFERENCES`, pictures beside the
    /// reference on failure, default PNG options.
    pub fn new(metric: Metric, threshold: f64) -> Self {
        Self {
            metric,
            threshold,
            output_dir: None,
            update: update_requested(),
            artifacts: Artifacts::OnFailure,
            png: PngOptions::default(),
        }
    }
}

/// The outcome of a deterministic check.
#[derive(Debug, Clone, PartialEq)]
pub struct MetricComparison {
    /// The reference's file stem.
    pub name: String,
    pub reference: PathBuf,
    pub metric: Metric,
    /// The metric's value; 0 when the reference was just (re)written.
    pub value: f64,
    pub threshold: f64,
    pub passed: bool,
    /// The reference was written from this render (update mode).
    pub updated: bool,
    /// The pictures, when written.
    pub actual_path: Option<PathBuf>,
    pub difference_path: Option<PathBuf>,
}

impl fmt::Display for MetricComparison {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.updated {
            return write!(
                f,
                "{}: reference {} updated",
                self.name,
                self.reference.display()
            );
        }
        let verdict = if self.passed { "passed" } else { "FAILED" };
        let relation = if self.passed { "<=" } else { "exceeds" };
        write!(
            f,
            "{}: {verdict}: {} = {:.6} {relation} threshold {} (reference {})",
            self.name,
            self.metric,
            self.value,
            self.threshold,
            self.reference.display()
        )?;
        if let (Some(a), Some(d)) = (&self.actual_path, &self.difference_path) {
            write!(f, "; wrote {} and {}", a.display(), d.display())?;
        }
        Ok(())
    }
}

/// Compares `actual` with the reference image at `reference` (`.png` or `.exr`) and returns the
/// outcome, passed or not; `Err` only when the check could not run (missing or unreadable
/// reference, size mismatch, unwritable pictures). `illum check` calls this.
///
/// With a PNG reference the render is first stored the way the PNG writer would store it
/// (`options.png`: exposure, tone map, encoding, quantisation) and decoded back, so that a render
/// compared with its own blessed PNG scores exactly 0. With an EXR reference linear values are
/// compared as they are.
pub fn check_render(
    actual: impl AsRef<Image>,
    reference: impl AsRef<Path>,
    options: &CheckOptions,
) -> Result<MetricComparison, ImageTestError> {
    let (actual, reference) = (actual.as_ref(), reference.as_ref());
    if options.threshold.is_nan() || options.threshold < 0.0 {
        return Err(ImageTestError::InvalidSetting {
            setting: "threshold",
            reason: format!("{} is not a number ≥ 0", options.threshold),
        });
    }
    let format = FileFormat::from_path(reference)?;
    let mut comparison = MetricComparison {
        name: test_name(reference),
        reference: reference.to_path_buf(),
        metric: options.metric,
        value: 0.0,
        threshold: options.threshold,
        passed: true,
        updated: false,
        actual_path: None,
        difference_path: None,
    };
    if options.update {
        create_parent(reference)?;
        let rendered = Rendered {
            color: actual.clone(),
            layers: Vec::new(),
        };
        let exr = ExrOptions {
            alpha: true,
            ..ExrOptions::default()
        };
        write_image(&rendered, reference, &options.png, &exr)?;
        comparison.updated = true;
        return Ok(comparison);
    }
    if !reference.exists() {
        return Err(ImageTestError::MissingReference {
            path: reference.to_path_buf(),
        });
    }
    let expected = read_image(reference, options.png.encoding)?.color;
    let metric_error = |source| ImageTestError::Metric {
        reference: reference.to_path_buf(),
        source,
    };
    let (test, display) = match format {
        FileFormat::Png => (
            as_stored_in_png(actual, &options.png),
            // Both sides are decoded code values now: only the encoding is left to apply.
            DisplayTransform {
                exposure: 0.0,
                tonemap: Tonemap::Clamp,
                encoding: options.png.encoding,
            },
        ),
        FileFormat::Exr => (actual.clone(), options.png.display()),
    };
    let flip_options = FlipOptions {
        display,
        ..FlipOptions::default()
    };
    let flip_result = match options.metric {
        Metric::FlipMean | Metric::FlipP99 => {
            Some(flip(&test, &expected, &flip_options).map_err(metric_error)?)
        }
        Metric::Rmse | Metric::RelMse => None,
    };
    comparison.value = match options.metric {
        Metric::FlipMean => flip_result.as_ref().map_or(f64::NAN, |f| f.mean),
        Metric::FlipP99 => flip_result.as_ref().map_or(f64::NAN, |f| f.p99),
        Metric::Rmse => rmse(&test, &expected).map_err(metric_error)?.all,
        Metric::RelMse => relative_mse(&test, &expected).map_err(metric_error)?.all,
    };
    comparison.passed = comparison.value <= options.threshold;
    let write = match options.artifacts {
        Artifacts::Always => true,
        Artifacts::OnFailure => !comparison.passed,
        Artifacts::Never => false,
    };
    if write {
        let paths = ArtifactPaths::new(reference, options.output_dir.as_deref());
        let difference = match (options.metric, &flip_result) {
            (Metric::FlipMean | Metric::FlipP99, Some(f)) => flip_heatmap(&f.map),
            _ => scaled_difference(&test, &expected),
        };
        paths.write(actual, &options.png, &difference)?;
        comparison.actual_path = Some(paths.actual);
        comparison.difference_path = Some(paths.difference);
    }
    Ok(comparison)
}

/// [`check_render`] for `cargo test`: returns the outcome when the render matches (or the
/// reference was updated) and panics otherwise, with the metric, its threshold and the
/// `-actual.png` / `-difference.png` written, or the reason the check could not run.
#[track_caller]
pub fn assert_render_matches(
    actual: impl AsRef<Image>,
    reference: impl AsRef<Path>,
    options: &CheckOptions,
) -> MetricComparison {
    match check_render(actual, reference, options) {
        Ok(comparison) if comparison.passed => comparison,
        Ok(comparison) => panic!("image test failed: {comparison}"),
        Err(e) => panic!("image test could not run: {e}"),
    }
}

/// The image a PNG written with `png` would read back as (decoded with the same encoding).
fn as_stored_in_png(image: &Image, png: &PngOptions) -> Image {
    let max = if png.bits == 16 { 65535.0 } else { 255.0 };
    let display = png.display();
    let pixels = image
        .pixels
        .iter()
        .map(|p| {
            let d = display.apply(p.truncate());
            let q = |v: f32| png.encoding.decode((v * max).round() / max);
            Vec4::new(q(d.x), q(d.y), q(d.z), p.w)
        })
        .collect();
    Image {
        width: image.width,
        height: image.height,
        pixels,
    }
}

/// `|test − reference|` per channel, scaled so the largest difference is 1 (white).
fn scaled_difference(test: &Image, reference: &Image) -> Image {
    let diffs: Vec<Vec4> = test
        .pixels
        .iter()
        .zip(&reference.pixels)
        .map(|(a, b)| (*a - *b).abs())
        .collect();
    let largest = diffs
        .iter()
        .map(|d| d.truncate().max_element())
        .fold(0.0f32, f32::max);
    let scale = if largest > 0.0 { 1.0 / largest } else { 0.0 };
    Image {
        width: test.width,
        height: test.height,
        pixels: diffs
            .into_iter()
            .map(|d| (d.truncate() * scale).extend(1.0))
            .collect(),
    }
}

#[cfg(test)]
#[path = "golden_tests.rs"]
mod tests;
