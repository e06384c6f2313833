//! Golden-image tests for `cargo test` (ours and users') and for `illum check`.
//!
//! Every check takes the thing tested first (an [`Image`](crate::image::Image), a
//! [`Rendered`], or a whole [`LocalRender`](crate::raster::LocalRender) /
//! [`GlobalRender`](crate::trace::GlobalRender)), then the reference's path, then its options.
//! A `check_*` function returns the outcome, passed or not, as `Ok` (and `Err` only when it could
//! not run); an `assert_*` function panics with the outcome when it did not pass.
//!
//! Two ways to compare a render with a committed reference:
//! - **Deterministic** ([`check_render`], [`assert_render_matches`]): one [`Metric`] (FLIP mean or
//!   99th percentile, RMSE, relative MSE) against a threshold. For the rasteriser, whose output is
//!   the same on every run.
//! - **Statistical** ([`check_statistical`], [`assert_statistically_matches`]): for path-traced
//!   output, whose noise would make any fixed threshold either flaky or blind. A per-pixel Welch
//!   t-test of the render's mean against the reference's mean, using both variances and sample
//!   counts, Šidák-corrected; the render passes when at least 99.75 % of pixels accept, as
//!   Mitsuba 3's `test_renders.py` does.
//!
//! On failure (or always, if asked) both write `<name>-actual.png` and `<name>-difference.png`,
//! `<name>` being the reference's file stem, beside the reference or in a chosen directory, in the
//! style of wgpu's test harness. Setting `ILLUM_UPDATE_REFERENCES=1` (or
//! [`CheckOptions::update`]) blesses the current render as the new reference instead of comparing.
//!
//! ```no_run
//! use illum::glam::Vec4;
//! use illum::image::Image;
//! use illum::testing::{CheckOptions, Metric, assert_render_matches};
//!
//! // In a real test this is the renderer's output.
//! let image = Image::new(64, 64, Vec4::new(0.2, 0.4, 0.6, 1.0));
//! // Document what sets each threshold, e.g.: FLIP mean 0.01 is well under what a one-pixel
//! // shift of the silhouette costs on this scene.
//! let options = CheckOptions::new(Metric::FlipMean, 0.01);
//! assert_render_matches(&image, "tests/data/golden/brass.png", &options);
//! ```

pub(crate) mod artifacts;
mod golden;
mod statistical;
mod student_t;

use std::path::PathBuf;

pub use golden::{
    Artifacts, CheckOptions, Metric, MetricComparison, assert_render_matches, check_render,
};
pub use statistical::{
    StatisticalComparison, StatisticalOptions, assert_statistically_matches, check_statistical,
    statistics_layers,
};
pub(crate) use statistical::{sample_count_layer, sample_variance_layer};

use std::fmt;
use std::path::Path;

use crate::image::metrics::MetricError;
use crate::image::{ImageError, Rendered};

/// Which check to run: what `illum check` chooses between with `--metric` or `--statistical`.
/// The default is [`CheckOptions::default`] (FLIP mean ≤ 0.01).
#[derive(Debug, Clone, PartialEq)]
pub enum Check {
    /// Deterministic: one metric against a threshold (raster output).
    Metric(CheckOptions),
    /// Statistical: per-pixel t-test against a mean + variance reference (path-traced output).
    Statistical(StatisticalOptions),
}

impl Default for Check {
    fn default() -> Self {
        Check::Metric(CheckOptions::default())
    }
}

/// The outcome of [`check`].
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    Metric(MetricComparison),
    Statistical(StatisticalComparison),
}

impl Outcome {
    /// Passed (or the reference was updated).
    pub fn passed(&self) -> bool {
        match self {
            Outcome::Metric(c) => c.passed,
            Outcome::Statistical(s) => s.passed,
        }
    }

    /// The `-actual.png` and `-difference.png` written, if any.
    pub fn pictures(&self) -> Option<(&Path, &Path)> {
        let (a, d) = match self {
            Outcome::Metric(c) => (&c.actual_path, &c.difference_path),
            Outcome::Statistical(s) => (&s.actual_path, &s.difference_path),
        };
        Some((a.as_deref()?, d.as_deref()?))
    }
}

impl fmt::Display for Outcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Outcome::Metric(c) => c.fmt(f),
            Outcome::Statistical(s) => s.fmt(f),
        }
    }
}

/// Runs either check on a render: [`check_render`] on its colour, or [`check_statistical`] on
/// colour and layers. `Ok` whether it passed or not (see [`Outcome::passed`]); `Err` when it
/// could not run. This is the one call `illum check` needs; [`assert_check`] panics instead.
pub fn check(
    actual: impl AsRef<Rendered>,
    reference: impl AsRef<Path>,
    check: &Check,
) -> Result<Outcome, ImageTestError> {
    let actual = actual.as_ref();
    Ok(match check {
        Check::Metric(options) => Outcome::Metric(check_render(&actual.color, reference, options)?),
        Check::Statistical(options) => {
            Outcome::Statistical(check_statistical(actual, reference, options)?)
        }
    })
}

/// [`check`] for `cargo test`: returns the outcome when the render passes (or the reference was
/// updated) and panics otherwise, with the outcome or the reason the check could not run.
#[track_caller]
pub fn assert_check(
    actual: impl AsRef<Rendered>,
    reference: impl AsRef<Path>,
    check: &Check,
) -> Outcome {
    match self::check(actual, reference, check) {
        Ok(outcome) if outcome.passed() => outcome,
        Ok(outcome) => panic!("image test failed: {outcome}"),
        Err(e) => panic!("image test could not run: {e}"),
    }
}

/// The environment variable that blesses renders as references: `1`, `true` or `yes`.
pub const UPDATE_ENV: &str = "ILLUM_UPDATE_REFERENCES";

/// Whether [`UPDATE_ENV`] asks to bless references.
pub fn update_requested() -> bool {
    update_flag(std::env::var(UPDATE_ENV).ok().as_deref())
}

fn update_flag(value: Option<&str>) -> bool {
    matches!(
        value.map(|v| v.trim().to_ascii_lowercase()).as_deref(),
        Some("1" | "true" | "yes")
    )
}

/// Why an image test could not run, or that it ran and failed.
#[derive(Debug, thiserror::Error)]
pub enum ImageTestError {
    #[error(transparent)]
    Image(#[from] ImageError),
    #[error("{}: cannot compare with the render: {source}", reference.display())]
    Metric {
        reference: PathBuf,
        #[source]
        source: MetricError,
    },
    #[error(
        "reference {} does not exist; run with {UPDATE_ENV}=1 (or `illum check --update`) to create it from this render",
        path.display()
    )]
    MissingReference { path: PathBuf },
    #[error("{}: {reason}", path.display())]
    InvalidReference { path: PathBuf, reason: String },
    #[error("the render cannot be tested: {reason}")]
    InvalidRender { reason: String },
    #[error("invalid test setting {setting}: {reason}")]
    InvalidSetting {
        setting: &'static str,
        reason: String,
    },
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec4;

    #[test]
    fn check_dispatches_and_reports() {
        let dir = tempfile::tempdir().unwrap();
        let rendered = Rendered {
            color: crate::image::Image::new(4, 4, Vec4::splat(0.5)),
            layers: Vec::new(),
        };
        let reference = dir.path().join("r.png");
        let metric = |update| {
            Check::Metric(CheckOptions {
                update,
                artifacts: Artifacts::Always,
                ..CheckOptions::new(Metric::Rmse, 0.0)
            })
        };
        assert!(
            check(&rendered, &reference, &metric(true))
                .unwrap()
                .passed()
        );
        let outcome = check(&rendered, &reference, &metric(false)).unwrap();
        assert!(outcome.passed());
        let (actual, difference) = outcome.pictures().unwrap();
        assert!(actual.ends_with("r-actual.png") && difference.exists());
        assert!(outcome.to_string().contains("rmse = 0.000000"));

        let statistical = Check::Statistical(StatisticalOptions {
            update: false,
            ..StatisticalOptions::default()
        });
        let err = check(&rendered, &reference, &statistical).unwrap_err();
        assert!(err.to_string().contains("must be an EXR"));
    }

    #[test]
    fn update_flag_values() {
        for yes in ["1", "true", "YES", " 1 "] {
            assert!(update_flag(Some(yes)), "{yes}");
        }
        for no in [None, Some(""), Some("0"), Some("no"), Some("false")] {
            assert!(!update_flag(no), "{no:?}");
        }
    }
}
