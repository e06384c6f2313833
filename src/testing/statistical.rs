//! Statistical image test for Monte Carlo renders (after Mitsuba 3's `test_renders.py`).
//!
//! Per pixel and channel, the render's mean `a` (from `n_a` samples with per-sample variance
//! `s_a²`) is tested against the reference mean `r` (`n_r`, `s_r²`) with Welch's t-test:
//! `t = (a − r) / sqrt(s_a²/n_a + s_r²/n_r)` with Welch–Satterthwaite degrees of freedom. If the
//! render carries no variance layer, the reference's `s_r²` stands in for `s_a²` (what Mitsuba
//! does). Where both variances are 0 (background, directly seen emitters) the pixel accepts only
//! when the means agree to 1e-5 relative.
//!
//! With `m = 3 · pixels` tests at family-wise level α (default 0.01), each test rejects when its
//! p-value is below the Šidák level `1 − (1 − α)^(1/m)`; a pixel accepts when its three channels
//! do; the image passes when at least [`StatisticalOptions::min_accepted`] (99.75 %) of pixels
//! accept. A render from the same distribution as the reference then passes with probability
//! ≥ 99 %, while a bias of a few standard errors fails nearly every pixel.
//!
//! With [`StatisticalOptions::reference_exact`] the reference is a plain EXR taken as noise-free
//! (`s_r² = 0`), and the test becomes a one-sample t-test with `n_a − 1` degrees of freedom.
//!
//! Layers (EXR, see [`statistics_layers`]): [`SAMPLE_VARIANCE_LAYER`] `variance` with channels
//! R, G, B, the unbiased variance of **one sample** (not of the pixel's mean: the test divides
//! by the count itself); [`SAMPLE_COUNT_LAYER`] `samples` with one channel (`N`), the number of
//! samples averaged into the pixel. The path tracer writes both with exactly this meaning, so an
//! EXR from `illum render --mode global -o FILE.exr` is a reference or a render as it is.

use std::fmt;
use std::path::{Path, PathBuf};

use glam::{Vec3, Vec4};

use super::artifacts::{ArtifactPaths, create_parent, test_name};
use super::student_t::two_sided_p;
use super::{ImageTestError, update_requested};
use crate::image::metrics::flip_heatmap;
use crate::image::{
    ExrOptions, FileFormat, Image, Layer, PngOptions, Rendered, SAMPLE_COUNT_LAYER,
    SAMPLE_VARIANCE_LAYER, read_exr, write_exr,
};

/// Builds the two layers a statistical reference or render carries, in the image's pixel order:
/// each pixel's unbiased variance of one sample ([`SAMPLE_VARIANCE_LAYER`]) and its sample count
/// ([`SAMPLE_COUNT_LAYER`]). The path tracer's film builds its layers with this too.
pub fn statistics_layers(sample_variance: &[Vec3], samples: &[f32]) -> [Layer; 2] {
    [
        sample_variance_layer(sample_variance.iter().flat_map(|v| v.to_array()).collect()),
        sample_count_layer(samples.to_vec()),
    ]
}

/// The [`SAMPLE_VARIANCE_LAYER`] from interleaved R, G, B values.
pub(crate) fn sample_variance_layer(data: Vec<f32>) -> Layer {
    Layer {
        name: SAMPLE_VARIANCE_LAYER.into(),
        channels: vec!["R".into(), "G".into(), "B".into()],
        data,
    }
}

/// The [`SAMPLE_COUNT_LAYER`] (channel `N`).
pub(crate) fn sample_count_layer(data: Vec<f32>) -> Layer {
    Layer {
        name: SAMPLE_COUNT_LAYER.into(),
        channels: vec!["N".into()],
        data,
    }
}

/// Settings of a statistical check.
#[derive(Debug, Clone, PartialEq)]
pub struct StatisticalOptions {
    /// Family-wise significance level before the Šidák correction (Mitsuba: 0.01).
    pub alpha: f64,
    /// Fraction of pixels that must accept (Mitsuba: 0.9975).
    pub min_accepted: f64,
    /// Samples per pixel of the render when it has no `samples` layer.
    pub samples: Option<f64>,
    /// Take the reference's colour as the exact expected value (variance 0, no layers needed):
    /// a one-sample t-test of the render, which must then carry its `variance` layer. For a
    /// converged reference from another renderer (e.g. Mitsuba's 32768-spp EXR, whose own noise
    /// is small next to the render's).
    pub reference_exact: bool,
    /// Where the pictures go; `None` puts them beside the reference. Created if missing.
    pub output_dir: Option<PathBuf>,
    /// Write the render (with its layers) as the new reference (creating its directory) instead
    /// of comparing.
    pub update: bool,
    pub artifacts: super::Artifacts,
    /// How `-actual.png` is written.
    pub png: PngOptions,
}

impl Default for StatisticalOptions {
    /// Mitsuba's α = 0.01 and 99.75 %; update from `ILLUM_UPDATE_REFERENCES`; pictures on failure.
    fn default() -> Self {
        Self {
            alpha: 0.01,
            min_accepted: 0.9975,
            samples: None,
            reference_exact: false,
            output_dir: None,
            update: update_requested(),
            artifacts: super::Artifacts::OnFailure,
            png: PngOptions::default(),
        }
    }
}

/// The outcome of a statistical check.
#[derive(Debug, Clone, PartialEq)]
pub struct StatisticalComparison {
    pub name: String,
    pub reference: PathBuf,
    /// Fraction of pixels whose three channels all accept.
    pub accepted: f64,
    pub min_accepted: f64,
    /// The Šidák-corrected per-test significance level.
    pub per_test_level: f64,
    /// Number of pixels rejected.
    pub rejected_pixels: usize,
    pub passed: bool,
    pub updated: bool,
    pub actual_path: Option<PathBuf>,
    pub difference_path: Option<PathBuf>,
}

impl fmt::Display for StatisticalComparison {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.updated {
            return write!(
                f,
                "{}: reference {} updated",
                self.name,
                self.reference.display()
            );
        }
        write!(
            f,
            "{}: {}: {:.3} % of pixels accept the t-test (need {:.3} %), {} rejected, per-test level {:.3e} (reference {})",
            self.name,
            if self.passed { "passed" } else { "FAILED" },
            100.0 * self.accepted,
            100.0 * self.min_accepted,
            self.rejected_pixels,
            self.per_test_level,
            self.reference.display()
        )?;
        if let (Some(a), Some(d)) = (&self.actual_path, &self.difference_path) {
            write!(f, "; wrote {} and {}", a.display(), d.display())?;
        }
        Ok(())
    }
}

/// Per-pixel statistics of one image: mean, variance of one sample (if known) and sample count.
struct Stats {
    mean: Vec<Vec4>,
    sample_variance: Option<Vec<Vec3>>,
    samples: Vec<f64>,
}

/// Reads the statistics layers; `file` is the reference's path, `None` for the render.
fn stats(
    rendered: &Rendered,
    samples: Option<f64>,
    file: Option<&Path>,
) -> Result<Stats, ImageTestError> {
    let pixels = rendered.color.pixels.len();
    let invalid = |reason: String| match file {
        Some(path) => ImageTestError::InvalidReference {
            path: path.to_path_buf(),
            reason,
        },
        None => ImageTestError::InvalidRender { reason },
    };
    let find = |name: &str, channels: usize| -> Result<Option<&Layer>, ImageTestError> {
        match rendered.layers.iter().find(|l| l.name == name) {
            None => Ok(None),
            Some(l) if l.channels.len() == channels && l.data.len() == channels * pixels => {
                Ok(Some(l))
            }
            Some(l) => Err(invalid(format!(
                "layer `{name}` has {} channel(s) and {} values; expected {channels} and {}",
                l.channels.len(),
                l.data.len(),
                channels * pixels
            ))),
        }
    };
    let sample_variance = find(SAMPLE_VARIANCE_LAYER, 3)?.map(|l| {
        l.data
            .chunks_exact(3)
            .map(|c| Vec3::new(c[0], c[1], c[2]))
            .collect()
    });
    let samples: Vec<f64> = match (find(SAMPLE_COUNT_LAYER, 1)?, samples) {
        (Some(l), _) => l.data.iter().map(|&n| n as f64).collect(),
        (None, Some(n)) => vec![n; pixels],
        (None, None) => {
            return Err(invalid(format!(
                "no `{SAMPLE_COUNT_LAYER}` layer and no sample count given"
            )));
        }
    };
    if let Some(bad) = samples.iter().find(|&&n| n.is_nan() || n < 2.0) {
        return Err(invalid(format!(
            "sample count {bad}: the t-test needs at least 2 samples per pixel"
        )));
    }
    Ok(Stats {
        mean: rendered.color.pixels.clone(),
        sample_variance,
        samples,
    })
}

/// Runs the statistical test of `actual` against the reference EXR (colour = mean, layers
/// `variance` and `samples`) and returns the outcome, passed or not; `Err` only when the test
/// could not run. `illum check` calls this for path-traced output.
pub fn check_statistical(
    actual: impl AsRef<Rendered>,
    reference: impl AsRef<Path>,
    options: &StatisticalOptions,
) -> Result<StatisticalComparison, ImageTestError> {
    let (actual, reference) = (actual.as_ref(), reference.as_ref());
    if FileFormat::from_path(reference)? != FileFormat::Exr {
        return Err(ImageTestError::InvalidReference {
            path: reference.to_path_buf(),
            reason: "a statistical reference must be an EXR with variance and samples layers"
                .into(),
        });
    }
    if !(options.alpha > 0.0 && options.alpha < 1.0) {
        return Err(ImageTestError::InvalidSetting {
            setting: "alpha",
            reason: format!("{} is not in (0, 1)", options.alpha),
        });
    }
    let mut outcome = StatisticalComparison {
        name: test_name(reference),
        reference: reference.to_path_buf(),
        accepted: 1.0,
        min_accepted: options.min_accepted,
        per_test_level: 0.0,
        rejected_pixels: 0,
        passed: true,
        updated: false,
        actual_path: None,
        difference_path: None,
    };
    let test = stats(actual, options.samples, None)?;
    if options.update {
        if test.sample_variance.is_none() {
            return Err(ImageTestError::InvalidRender {
                reason: format!(
                    "it has no `{SAMPLE_VARIANCE_LAYER}` layer to bless as a reference"
                ),
            });
        }
        let mut layers = actual.layers.clone();
        if !layers.iter().any(|l| l.name == SAMPLE_COUNT_LAYER) {
            let n: Vec<f32> = test.samples.iter().map(|&n| n as f32).collect();
            layers.push(sample_count_layer(n));
        }
        let exr = ExrOptions {
            alpha: true,
            ..ExrOptions::default()
        };
        create_parent(reference)?;
        write_exr(&actual.color, &layers, reference, &exr)?;
        outcome.updated = true;
        return Ok(outcome);
    }
    if !reference.exists() {
        return Err(ImageTestError::MissingReference {
            path: reference.to_path_buf(),
        });
    }
    let expected_file = read_exr(reference)?;
    let expected = if options.reference_exact {
        if test.sample_variance.is_none() {
            return Err(ImageTestError::InvalidRender {
                reason: format!(
                    "it needs a `{SAMPLE_VARIANCE_LAYER}` layer when the reference is taken as exact"
                ),
            });
        }
        let pixels = expected_file.color.pixels.len();
        Stats {
            mean: expected_file.color.pixels.clone(),
            sample_variance: Some(vec![Vec3::ZERO; pixels]),
            samples: vec![f64::INFINITY; pixels],
        }
    } else {
        stats(&expected_file, None, Some(reference))?
    };
    let Some(expected_variance) = &expected.sample_variance else {
        return Err(ImageTestError::InvalidReference {
            path: reference.to_path_buf(),
            reason: format!("no `{SAMPLE_VARIANCE_LAYER}` layer"),
        });
    };
    let (a, r) = (&actual.color, &expected_file.color);
    if (a.width, a.height) != (r.width, r.height) {
        return Err(ImageTestError::Metric {
            reference: reference.to_path_buf(),
            source: crate::image::metrics::MetricError::SizeMismatch {
                test_width: a.width,
                test_height: a.height,
                reference_width: r.width,
                reference_height: r.height,
            },
        });
    }

    let pixels = test.mean.len();
    let tests = 3.0 * pixels as f64;
    // 1 − (1 − α)^(1/m), computed without cancellation.
    let level = -((-options.alpha).ln_1p() / tests).exp_m1();
    let mut worst = vec![0.0f32; pixels]; // min p-value / level, capped at 1, for the picture
    let mut rejected = 0;
    for i in 0..pixels {
        let mut min_p = 1.0f64;
        for c in 0..3 {
            let var_r = expected_variance[i][c] as f64;
            let var_a = test
                .sample_variance
                .as_ref()
                .map_or(var_r, |v| v[i][c] as f64);
            let p = welch_p(
                test.mean[i][c] as f64,
                var_a,
                test.samples[i],
                expected.mean[i][c] as f64,
                var_r,
                expected.samples[i],
            );
            min_p = min_p.min(p);
        }
        // A NaN p-value (NaN in either image) rejects.
        if min_p.is_nan() || min_p <= level {
            rejected += 1;
        }
        // Picture: 0 (dark) for a comfortable accept, 1 (bright) at or past rejection, on a log
        // scale between p = 1 and p = level.
        worst[i] = (min_p.max(1e-300).ln() / level.ln()).clamp(0.0, 1.0) as f32;
    }
    outcome.per_test_level = level;
    outcome.rejected_pixels = rejected;
    outcome.accepted = 1.0 - rejected as f64 / pixels as f64;
    outcome.passed = outcome.accepted >= options.min_accepted;

    let write = match options.artifacts {
        super::Artifacts::Always => true,
        super::Artifacts::OnFailure => !outcome.passed,
        super::Artifacts::Never => false,
    };
    if write {
        let paths = ArtifactPaths::new(reference, options.output_dir.as_deref());
        let map = Image {
            width: a.width,
            height: a.height,
            pixels: worst.iter().map(|&e| Vec4::new(e, e, e, 1.0)).collect(),
        };
        paths.write(a, &options.png, &flip_heatmap(&map))?;
        outcome.actual_path = Some(paths.actual);
        outcome.difference_path = Some(paths.difference);
    }
    Ok(outcome)
}

/// [`check_statistical`] for `cargo test`: returns the outcome when the render passes (or the
/// reference was updated) and panics otherwise, with the outcome (share of pixels that accept,
/// the pictures written) or the reason the test could not run.
#[track_caller]
pub fn assert_statistically_matches(
    actual: impl AsRef<Rendered>,
    reference: impl AsRef<Path>,
    options: &StatisticalOptions,
) -> StatisticalComparison {
    match check_statistical(actual, reference, options) {
        Ok(outcome) if outcome.passed => outcome,
        Ok(outcome) => panic!("statistical image test failed: {outcome}"),
        Err(e) => panic!("statistical image test could not run: {e}"),
    }
}

/// Two-sided p-value of Welch's t-test for one pixel channel.
fn welch_p(mean_a: f64, var_a: f64, n_a: f64, mean_r: f64, var_r: f64, n_r: f64) -> f64 {
    let (se_a, se_r) = (var_a.max(0.0) / n_a, var_r.max(0.0) / n_r);
    let se2 = se_a + se_r;
    let diff = mean_a - mean_r;
    if diff.is_nan() || se2.is_nan() {
        return 0.0;
    }
    if se2 == 0.0 {
        let tolerance = 1e-5 * mean_a.abs().max(mean_r.abs()) + 1e-7;
        return if diff.abs() <= tolerance { 1.0 } else { 0.0 };
    }
    let dof = se2 * se2 / (se_a * se_a / (n_a - 1.0) + se_r * se_r / (n_r - 1.0));
    two_sided_p(diff / se2.sqrt(), dof)
}

#[cfg(test)]
#[path = "statistical_tests.rs"]
mod tests;
