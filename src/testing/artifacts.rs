//! Where the failure pictures go and how they are named: `<stem>-actual.png` and
//! `<stem>-difference.png`, beside the reference unless another directory is given.

use std::path::{Path, PathBuf};

use crate::image::{Image, ImageError, PngOptions, write_png};

/// The two files written for one reference.
pub(crate) struct ArtifactPaths {
    pub actual: PathBuf,
    pub difference: PathBuf,
}

impl ArtifactPaths {
    pub fn new(reference: &Path, output_dir: Option<&Path>) -> Self {
        let stem = reference
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "render".into());
        let dir = match output_dir {
            Some(dir) => dir.to_path_buf(),
            None => match reference.parent() {
                Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
                _ => PathBuf::from("."),
            },
        };
        Self {
            actual: dir.join(format!("{stem}-actual.png")),
            difference: dir.join(format!("{stem}-difference.png")),
        }
    }

    /// Writes both pictures; an explicitly given output directory is created if missing.
    pub fn write(
        &self,
        actual: &Image,
        actual_png: &PngOptions,
        difference: &Image,
    ) -> Result<(), ImageError> {
        if let Some(dir) = self.actual.parent() {
            std::fs::create_dir_all(dir).map_err(|source| ImageError::Io {
                path: dir.to_path_buf(),
                action: "create the output directory",
                source,
            })?;
        }
        write_png(actual, &self.actual, actual_png)?;
        // Difference pictures hold display values already.
        write_png(difference, &self.difference, &PngOptions::default())
    }
}

/// Name shown in messages: the reference's file stem.
pub(crate) fn test_name(reference: &Path) -> String {
    reference
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| reference.display().to_string())
}

/// Creates the directory a new reference goes into (blessing may start a new folder).
pub(crate) fn create_parent(reference: &Path) -> Result<(), ImageError> {
    match reference.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => {
            std::fs::create_dir_all(dir).map_err(|source| ImageError::Io {
                path: dir.to_path_buf(),
                action: "create the reference's directory",
                source,
            })
        }
        _ => Ok(()),
    }
}
