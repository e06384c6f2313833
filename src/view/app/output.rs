//! What the viewer writes: screenshots of the current view (PNG or EXR, the renderer's own
//! image where there is one), the window as composed, and the free file names `P` and
//! ctrl + `S` write to.

use std::path::{Path, PathBuf};

use glam::Vec4;

use super::App;
use crate::image::{ExrOptions, Image, PngOptions, Rendered, write_image};
use crate::view::{ViewError, ViewMode};

impl App {
    /// Writes the current view (without legend): the renderer's own image for the local and
    /// full-resolution global views (with its layers in an EXR), else the composed picture.
    pub(super) fn screenshot(&mut self, file: &Path) -> Result<(), ViewError> {
        self.read_local_if_shown()?;
        let picture = self
            .picture()
            .ok_or_else(|| ViewError::Window("no frame yet".into()))?;
        let png = picture.png_options(&self.state);
        let rendered = match self.state.view {
            ViewMode::Local => self.local.clone(),
            ViewMode::Global => self
                .current_global()
                .filter(|g| g.full_resolution)
                .map(|g| g.rendered.clone()),
            _ => None,
        }
        .unwrap_or_else(|| Rendered {
            color: picture.image.into_owned(),
            layers: Vec::new(),
        });
        write_file(file, &rendered, &png)
    }

    /// `P`: the current view into `file`; the outcome goes to the log (stderr).
    pub(in crate::view) fn user_screenshot(&mut self, file: &Path) {
        match self.screenshot(file) {
            Ok(()) => log::warn!("view: wrote {}", file.display()),
            Err(e) => log::error!("view: screenshot {}: {e}", file.display()),
        }
    }

    /// Writes the window as shown (legend included) as a PNG.
    pub(super) fn window_shot(&mut self, file: &Path) -> Result<(), ViewError> {
        let (frame, w, h) = self.frame()?;
        write_rgba8_png(file, &frame, w, h)
    }
}

/// An 8-bit RGBA frame as the window shows it, written as an opaque PNG.
pub(super) fn write_rgba8_png(file: &Path, rgba: &[u8], w: u32, h: u32) -> Result<(), ViewError> {
    let pixels = rgba
        .chunks_exact(4)
        .map(|p| {
            Vec4::new(
                p[0] as f32 / 255.0,
                p[1] as f32 / 255.0,
                p[2] as f32 / 255.0,
                1.0,
            )
        })
        .collect();
    let color = Image {
        width: w,
        height: h,
        pixels,
    };
    write_file(
        file,
        &Rendered {
            color,
            layers: Vec::new(),
        },
        &PngOptions::default(),
    )
}

fn write_file(file: &Path, rendered: &Rendered, png: &PngOptions) -> Result<(), ViewError> {
    if let Some(dir) = file.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| {
            ViewError::Image(crate::image::ImageError::Io {
                path: dir.to_path_buf(),
                action: "creating the folder of",
                source: e,
            })
        })?;
    }
    write_image(rendered, file, png, &ExrOptions::default())?;
    log::info!("view: wrote {}", file.display());
    Ok(())
}

/// A file name that does not exist yet, `illum-view-N.EXT` in the working folder: where `P`
/// writes screenshots and ctrl + `S` the edited scene.
pub(in crate::view) fn next_free_name(ext: &str) -> PathBuf {
    (1..)
        .map(|n| PathBuf::from(format!("illum-view-{n}.{ext}")))
        .find(|p| !p.exists())
        .expect("some number is free")
}
