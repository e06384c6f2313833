//! Writing an image a command made, and saying which files it wrote.

use std::path::{Path, PathBuf};

use anyhow::Context;
use illum::image::{ExrOptions, PngOptions, Rendered, write_image};

pub(super) fn write(
    path: &Path,
    rendered: &Rendered,
    png: &PngOptions,
    exr: &ExrOptions,
) -> anyhow::Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    write_image(rendered, path, png, exr)?;
    Ok(())
}

pub(super) fn report(files: &[PathBuf], quiet: bool) {
    if !quiet {
        for f in files {
            println!("wrote {}", f.display());
        }
    }
}
