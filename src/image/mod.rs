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

use std::fmt;

use glam::Vec4;

/// A linear RGBA image, row-major, row 0 at the top.
///
/// `{:?}` prints a summary (size and mean), not the pixels.
#[derive(Clone, PartialEq)]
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
/// `{:?}` prints the name, channels and value count, not the values.
#[derive(Clone, PartialEq)]
pub struct Layer {
    /// Layer name, e.g. `normal`; channels are written as `normal.X`, `normal.Y`, ...
    pub name: String,
    /// Channel names, e.g. `["X", "Y", "Z"]` or `["R", "G", "B"]` or `["Z"]`.
    pub channels: Vec<String>,
    pub data: Vec<f32>,
}

/// A colour image and its extra layers: what both renderers produce (inside
/// [`LocalRender`](crate::raster::LocalRender) and [`GlobalRender`](crate::trace::GlobalRender))
/// and what an EXR holds.
#[derive(Debug, Clone, PartialEq)]
pub struct Rendered {
    pub color: Image,
    pub layers: Vec<Layer>,
}

impl Rendered {
    /// The layer called `name`, if there is one.
    pub fn layer(&self, name: &str) -> Option<&Layer> {
        self.layers.iter().find(|l| l.name == name)
    }
}

/// Name of the layer with the unbiased **variance of one sample** per pixel and channel
/// (channels `R`, `G`, `B`): not the variance of the pixel's mean, which is this divided by the
/// pixel's [`SAMPLE_COUNT_LAYER`]. The path tracer writes it, `illum render -o FILE.exr` stores
/// it, and the statistical test ([`crate::testing::check_statistical`]) reads it, all with this
/// one meaning (docs/testing.md).
pub const SAMPLE_VARIANCE_LAYER: &str = "variance";
/// Name of the layer with the number of samples averaged into each pixel (one channel, `N`; any
/// one channel name is read).
pub const SAMPLE_COUNT_LAYER: &str = "samples";

impl fmt::Debug for Image {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = self.pixels.len().max(1) as f64;
        let sum = self
            .pixels
            .iter()
            .fold(glam::DVec4::ZERO, |s, p| s + p.as_dvec4());
        f.debug_struct("Image")
            .field("width", &self.width)
            .field("height", &self.height)
            .field("mean", &(sum / n).as_vec4().to_array())
            .finish_non_exhaustive()
    }
}

impl fmt::Debug for Layer {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Layer")
            .field("name", &self.name)
            .field("channels", &self.channels)
            .field("values", &self.data.len())
            .finish_non_exhaustive()
    }
}

impl AsRef<Image> for Image {
    fn as_ref(&self) -> &Image {
        self
    }
}

impl AsRef<Image> for Rendered {
    fn as_ref(&self) -> &Image {
        &self.color
    }
}

impl AsRef<Rendered> for Rendered {
    fn as_ref(&self) -> &Rendered {
        self
    }
}

#[cfg(test)]
mod debug_tests {
    use super::*;

    /// `{:?}` of a large image or layer is a line, not its pixels.
    #[test]
    fn debug_prints_a_summary() {
        let image = Image::new(512, 512, Vec4::new(0.25, 0.5, 1.0, 1.0));
        let text = format!("{image:?}");
        assert_eq!(
            text,
            "Image { width: 512, height: 512, mean: [0.25, 0.5, 1.0, 1.0], .. }"
        );
        let layer = Layer {
            name: "depth".into(),
            channels: vec!["Z".into()],
            data: vec![1.0; 512 * 512],
        };
        let rendered = Rendered {
            color: image,
            layers: vec![layer],
        };
        let text = format!("{rendered:?}");
        assert!(text.len() < 200, "{text}");
        assert!(
            text.contains("name: \"depth\"") && text.contains("values: 262144"),
            "{text}"
        );
    }
}
