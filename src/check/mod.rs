//! Headless image tests of whole scenes (`illum check`, and the gallery tests): render a scene
//! locally or globally and compare the render with a reference through [`crate::testing`].
//! A render whose size differs from the reference's is refused before it starts.

pub mod manifest;

use std::path::{Path, PathBuf};

use crate::image::{ImageError, Rendered, write_png};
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
    #[error("cannot read the size of reference {}: {reason}", path.display())]
    UnreadableReference { path: PathBuf, reason: String },
    #[error(
        "the render would be {}x{} but reference {} is {}x{}: render at the reference's size, \
         or bless a new reference",
        render.0, render.1, reference.display(), expected.0, expected.1
    )]
    SizeMismatch {
        reference: PathBuf,
        expected: (u32, u32),
        render: (u32, u32),
    },
}

/// The width and height of the reference image at `path`, from its header alone (PNG or EXR).
/// `None` when there is no such file (a check that blesses it, or reports it missing) or its
/// extension is neither (the comparison names the unsupported format).
pub fn reference_size(path: &Path) -> Result<Option<(u32, u32)>, CheckError> {
    if !path.exists() {
        return Ok(None);
    }
    let unreadable = |reason: String| CheckError::UnreadableReference {
        path: path.to_path_buf(),
        reason,
    };
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("png") => image::image_dimensions(path)
            .map(Some)
            .map_err(|e| unreadable(e.to_string())),
        Some("exr") => {
            let meta = exr::meta::MetaData::read_from_file(path, false)
                .map_err(|e| unreadable(e.to_string()))?;
            let size = meta
                .headers
                .first()
                .ok_or_else(|| unreadable("the file has no layer".into()))?
                .layer_size;
            let side = |v: usize| u32::try_from(v).map_err(|_| unreadable(format!("side {v}")));
            Ok(Some((side(size.width())?, side(size.height())?)))
        }
        _ => Ok(None),
    }
}

/// Writes `<stem>-actual.png` alone, where the check would put it, when it asks for pictures
/// always ([`testing::Artifacts::Always`]).
fn write_actual(rendered: &Rendered, reference: &Path, check: &Check) -> Result<(), CheckError> {
    let (artifacts, dir, png) = match check {
        Check::Metric(o) => (o.artifacts, o.output_dir.as_deref(), &o.png),
        Check::Statistical(o) => (o.artifacts, o.output_dir.as_deref(), &o.png),
    };
    if artifacts != testing::Artifacts::Always {
        return Ok(());
    }
    let actual = testing::artifacts::ArtifactPaths::new(reference, dir).actual;
    if let Some(parent) = actual.parent() {
        std::fs::create_dir_all(parent).map_err(|source| {
            ImageTestError::from(ImageError::Io {
                path: parent.to_path_buf(),
                action: "create the output directory",
                source,
            })
        })?;
    }
    write_png(&rendered.color, &actual, png).map_err(ImageTestError::from)?;
    Ok(())
}

fn blesses(check: &Check) -> bool {
    match check {
        Check::Metric(o) => o.update,
        Check::Statistical(o) => o.update,
    }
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
        Mode::Local => raster::render(scene, raster_options)?.rendered,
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
    let outcome = match testing::check(rendered, reference, check) {
        Err(e @ ImageTestError::MissingReference { .. }) => {
            // Nothing to compare with, but the render is still worth a look (or a bless).
            write_actual(rendered, reference, check)?;
            return Err(e.into());
        }
        result => result?,
    };
    if !blesses(check) {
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

/// Renders `scene` in `mode` and compares it with `reference`: what `illum check` does. Unless
/// the check blesses a new reference, a scene whose size is not the reference's is refused
/// ([`CheckError::SizeMismatch`]) before anything is rendered.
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
    if !blesses(check) {
        let size = (scene.settings.width, scene.settings.height);
        if let Some(expected) = reference_size(reference)?
            && expected != size
        {
            return Err(CheckError::SizeMismatch {
                reference: reference.to_path_buf(),
                expected,
                render: size,
            });
        }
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

    #[test]
    fn a_reference_of_another_size_is_refused_before_rendering() {
        let dir = tempfile::tempdir().unwrap();
        let png = dir.path().join("r.png");
        crate::image::write_png(
            &crate::image::Image::new(6, 4, glam::Vec4::ONE),
            &png,
            &Default::default(),
        )
        .unwrap();
        assert_eq!(reference_size(&png).unwrap(), Some((6, 4)));
        assert_eq!(reference_size(&dir.path().join("none.png")).unwrap(), None);
        let mut scene = crate::scene::default_scene();
        (scene.settings.width, scene.settings.height) = (6, 5);
        // A device that does not exist: rendering would fail with another error.
        let raster = RasterOptions {
            device: Some("no such device".into()),
            ..RasterOptions::default()
        };
        let check = Check::Metric(testing::CheckOptions::new(testing::Metric::Rmse, 0.0));
        let err = check_scene(
            &scene,
            Mode::Local,
            &png,
            &check,
            &raster,
            &TraceOptions::from_scene(&scene),
        )
        .unwrap_err();
        assert!(matches!(err, CheckError::SizeMismatch { .. }), "{err}");
        let text = err.to_string();
        assert!(text.contains("6x5") && text.contains("6x4"), "{text}");
    }
}
