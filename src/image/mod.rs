//! Linear `f32` RGBA images, the one type both renderers produce, with PNG/EXR I/O and metrics.
//!
//! Row 0 is the top of the image. Values are linear radiance (or linear OpenGL colour); exposure,
//! tone mapping and encoding happen only when writing a PNG (or when FLIP looks at an image).
//!
//! - [`write_png`] / [`read_png`]: 8- or 16-bit, through [`PngOptions`]. The one default both
//!   renderers use is 8-bit, exposure 0, [`Tonemap::Clamp`], [`Encoding::Linear`]: classic
//!   OpenGL's framebuffer, `round(clamp(v, 0, 1) · 255)`, byte-identical to the Mesa references.
//! - [`write_exr`] / [`read_exr`]: float32 or half, RGB(A) plus named [`Layer`]s.
//! - [`write_image`] / [`read_image`]: either, by extension.
//! - Every writer is atomic ([`write_atomic`]): temporary file in the target directory, then
//!   rename; a failure leaves no file and no temporary behind, and never touches an existing one.
//! - [`metrics`]: RMSE, relative MSE, PSNR, SSIM, FLIP, mean luminance, signed difference.

mod atomic;
mod error;
mod exr;
mod exr_metadata;
mod file;
pub mod metrics;
mod png;
mod tonemap;

pub use self::exr::{ExrOptions, ExrPrecision, read_exr, write_exr};
pub use self::exr_metadata::{
    CameraMatrices, ExrMetadata, SppRange, command_line, read_exr_matrices, read_exr_metadata,
};
pub use self::png::{PngOptions, read_png, write_png};
pub use atomic::{discard_pending_writes, write_atomic};
pub use error::ImageError;
pub use file::{FileFormat, read_image, write_image};
pub use tonemap::{
    DisplayTransform, Encoding, Tonemap, aces_narkowicz, reinhard, srgb_eotf, srgb_oetf,
};

use glam::Vec4;

/// A linear RGBA image, row-major, row 0 at the top.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<Vec4>,
}

impl Image {
    pub fn new(width: u32, height: u32, fill: Vec4) -> Self {
        Self {
            width,
            height,
            pixels: vec![fill; width as usize * height as usize],
        }
    }

    pub fn get(&self, x: u32, y: u32) -> Vec4 {
        self.pixels[y as usize * self.width as usize + x as usize]
    }

    pub fn set(&mut self, x: u32, y: u32, v: Vec4) {
        self.pixels[y as usize * self.width as usize + x as usize] = v;
    }
}

/// An extra image layer (AOV) stored beside the colour in an EXR: depth, normal, variance, ...
/// `data` holds `channels.len()` interleaved values per pixel, in the colour image's pixel order.
#[derive(Debug, Clone, PartialEq)]
pub struct Layer {
    /// Layer name, e.g. `normal`; channels are written as `normal.X`, `normal.Y`, ...
    pub name: String,
    /// Channel names, e.g. `["X", "Y", "Z"]` or `["R", "G", "B"]` or `["Z"]`.
    pub channels: Vec<String>,
    pub data: Vec<f32>,
}

/// What a renderer returns: the colour image and any extra layers it was asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct Rendered {
    pub color: Image,
    pub layers: Vec<Layer>,
}
