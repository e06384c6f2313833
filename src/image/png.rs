//! PNG files: 8- or 16-bit RGB(A) through a [`DisplayTransform`], and back to linear.
//!
//! Writing: each colour channel `v` becomes `round(d · (2^bits − 1))` where `d` is
//! [`DisplayTransform::apply`] of `v` (exposure, tone map, encoding; always in [0, 1]). With the
//! default options (8 bits, exposure 0, [`Tonemap::Clamp`], [`Encoding::Linear`]) that is
//! `round(clamp(v, 0, 1) · 255)`, exactly how the OpenGL references were stored. NaN is an error
//! naming the pixel (a NaN in a render is a bug to surface, not a colour); ±∞ clamp like any other
//! value.
//!
//! Alpha: by default only RGB is written and alpha is dropped (a PNG viewer would otherwise
//! composite over its own background). With [`PngOptions::alpha`] the alpha channel is written
//! as straight (unassociated) alpha, clamped to [0, 1], never tone mapped, exposed or encoded;
//! colour is not divided by alpha.
//!
//! Reading: code values are divided by `2^bits − 1` and decoded with the given [`Encoding`]
//! (tone mapping and exposure are not inverted). Grey images give R = G = B; a missing alpha
//! channel reads as 1.

use std::io::BufReader;
use std::path::Path;

use ::image::{ExtendedColorType, ImageEncoder, ImageFormat, ImageReader};
use glam::Vec4;

use super::atomic::write_atomic;
use super::tonemap::{DisplayTransform, Encoding, Tonemap};
use super::{Image, ImageError};

/// How a linear image becomes PNG code values. See the module docs for the exact formula.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PngOptions {
    /// Bits per channel: 8 or 16.
    pub bits: u8,
    /// In stops: values are multiplied by `2^exposure`.
    pub exposure: f32,
    pub tonemap: Tonemap,
    pub encoding: Encoding,
    /// Write an alpha channel (straight alpha); otherwise RGB only.
    pub alpha: bool,
}

impl Default for PngOptions {
    /// 8-bit RGB, exposure 0, clamp, linear: classic OpenGL's framebuffer, used by both renderers.
    fn default() -> Self {
        Self {
            bits: 8,
            exposure: 0.0,
            tonemap: Tonemap::Clamp,
            encoding: Encoding::Linear,
            alpha: false,
        }
    }
}

impl PngOptions {
    /// The display transform these options apply to colour.
    pub fn display(&self) -> DisplayTransform {
        DisplayTransform {
            exposure: self.exposure,
            tonemap: self.tonemap,
            encoding: self.encoding,
        }
    }
}

/// Writes `image` to `path` as a PNG, atomically (see [`write_atomic`]).
pub fn write_png(
    image: &Image,
    path: impl AsRef<Path>,
    options: &PngOptions,
) -> Result<(), ImageError> {
    let path = path.as_ref();
    write_atomic(path, |writer| {
        let (bytes, color) = encode_pixels(path, image, options)?;
        ::image::codecs::png::PngEncoder::new(writer)
            .write_image(&bytes, image.width, image.height, color)
            .map_err(|source| ImageError::Png {
                path: path.to_path_buf(),
                action: "encoding",
                source,
            })
    })
}

/// Quantises the image: native-endian bytes as `PngEncoder::write_image` expects them.
fn encode_pixels(
    path: &Path,
    image: &Image,
    options: &PngOptions,
) -> Result<(Vec<u8>, ExtendedColorType), ImageError> {
    check_layout(path, image)?;
    let channels = if options.alpha { 4 } else { 3 };
    let (max, color) = match (options.bits, options.alpha) {
        (8, false) => (255.0, ExtendedColorType::Rgb8),
        (8, true) => (255.0, ExtendedColorType::Rgba8),
        (16, false) => (65535.0, ExtendedColorType::Rgb16),
        (16, true) => (65535.0, ExtendedColorType::Rgba16),
        (bits, _) => {
            return Err(ImageError::InvalidOption {
                path: path.to_path_buf(),
                option: "bits",
                reason: format!("{bits} bits per channel; a PNG takes 8 or 16"),
            });
        }
    };
    let display = options.display();
    let per_value = if options.bits == 8 { 1 } else { 2 };
    let mut bytes = Vec::with_capacity(image.pixels.len() * channels * per_value);
    for (i, p) in image.pixels.iter().enumerate() {
        for (c, name) in ['R', 'G', 'B', 'A'].into_iter().enumerate().take(channels) {
            if p[c].is_nan() {
                return Err(ImageError::NonFinite {
                    path: path.to_path_buf(),
                    x: (i % image.width as usize) as u32,
                    y: (i / image.width as usize) as u32,
                    channel: name,
                    value: p[c],
                });
            }
        }
        let d = display.apply(p.truncate());
        let mut values = [d.x, d.y, d.z, p.w.clamp(0.0, 1.0)];
        for v in &mut values {
            *v = (*v * max).round();
        }
        for &v in &values[..channels] {
            if options.bits == 8 {
                bytes.push(v as u8);
            } else {
                bytes.extend_from_slice(&(v as u16).to_ne_bytes());
            }
        }
    }
    Ok((bytes, color))
}

/// The pixel buffer matches the size, and the size is one a PNG can hold.
pub(crate) fn check_layout(path: &Path, image: &Image) -> Result<(), ImageError> {
    let expected = image.width as u64 * image.height as u64;
    if image.pixels.len() as u64 != expected {
        return Err(ImageError::PixelCount {
            path: path.to_path_buf(),
            width: image.width,
            height: image.height,
            pixels: image.pixels.len(),
        });
    }
    if image.width == 0 || image.height == 0 {
        return Err(ImageError::Size {
            path: path.to_path_buf(),
            width: image.width,
            height: image.height,
            reason: "an image needs at least one pixel",
        });
    }
    Ok(())
}

/// Reads a PNG (8 or 16 bit, grey or RGB, with or without alpha) into a linear image,
/// decoding colour with `encoding`.
pub fn read_png(path: impl AsRef<Path>, encoding: Encoding) -> Result<Image, ImageError> {
    let path = path.as_ref();
    let file = std::fs::File::open(path).map_err(|source| ImageError::Io {
        path: path.to_path_buf(),
        action: "open",
        source,
    })?;
    let decoded = ImageReader::with_format(BufReader::new(file), ImageFormat::Png)
        .decode()
        .map_err(|source| ImageError::Png {
            path: path.to_path_buf(),
            action: "decoding",
            source,
        })?;
    let (width, height) = (decoded.width(), decoded.height());
    let decode = |r: f32, g: f32, b: f32, a: f32| {
        Vec4::new(
            encoding.decode(r),
            encoding.decode(g),
            encoding.decode(b),
            a,
        )
    };
    let pixels = if decoded.color().bytes_per_pixel() / decoded.color().channel_count() > 1 {
        let rgba = decoded.into_rgba16();
        let n = |v: u16| v as f32 / 65535.0;
        rgba.pixels()
            .map(|p| decode(n(p[0]), n(p[1]), n(p[2]), n(p[3])))
            .collect()
    } else {
        let rgba = decoded.into_rgba8();
        let n = |v: u8| v as f32 / 255.0;
        rgba.pixels()
            .map(|p| decode(n(p[0]), n(p[1]), n(p[2]), n(p[3])))
            .collect()
    };
    Ok(Image {
        width,
        height,
        pixels,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(width: u32, height: u32) -> Image {
        let mut img = Image::new(width, height, Vec4::ZERO);
        for y in 0..height {
            for x in 0..width {
                let t = (y * width + x) as f32 / (width * height - 1) as f32;
                img.set(x, y, Vec4::new(t, 1.0 - t, 0.5 * t, 0.25 + 0.5 * t));
            }
        }
        img
    }

    fn raw_rgb8(path: &Path) -> Vec<u8> {
        ::image::open(path).unwrap().into_rgb8().into_raw()
    }

    #[test]
    fn default_is_round_of_clamped_value_times_255() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.png");
        let mut img = Image::new(4, 1, Vec4::ONE);
        img.pixels = vec![
            Vec4::new(0.5, 0.25, 2.0, 1.0),
            Vec4::new(-1.0, 1.0 / 255.0, 0.501 / 255.0, 1.0),
            Vec4::new(f32::INFINITY, 0.0, 0.999, 1.0),
            Vec4::new(0.1, 0.2, 0.3, 1.0),
        ];
        write_png(&img, &path, &PngOptions::default()).unwrap();
        assert_eq!(
            raw_rgb8(&path),
            [128, 64, 255, 0, 1, 1, 255, 0, 255, 26, 51, 77]
        );
    }

    #[test]
    fn sixteen_bit_round_trip_is_within_half_a_step() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a16.png");
        let img = ramp(16, 8);
        let opts = PngOptions {
            bits: 16,
            alpha: true,
            ..PngOptions::default()
        };
        write_png(&img, &path, &opts).unwrap();
        let back = read_png(&path, Encoding::Linear).unwrap();
        assert_eq!((back.width, back.height), (16, 8));
        for (a, b) in img.pixels.iter().zip(&back.pixels) {
            assert!(
                (*a - *b).abs().max_element() <= 0.5 / 65535.0 + 1e-7,
                "{a} {b}"
            );
        }
    }

    #[test]
    fn srgb_round_trip_and_alpha_default() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.png");
        let img = ramp(8, 8);
        let opts = PngOptions {
            encoding: Encoding::Srgb,
            ..PngOptions::default()
        };
        write_png(&img, &path, &opts).unwrap();
        // 0.5 linear is sRGB 0.7354 -> code 188, not 128.
        let mut half = Image::new(1, 1, Vec4::new(0.5, 0.5, 0.5, 1.0));
        write_png(&half, dir.path().join("h.png"), &opts).unwrap();
        assert_eq!(raw_rgb8(&dir.path().join("h.png")), [188, 188, 188]);
        let back = read_png(&path, Encoding::Srgb).unwrap();
        for (a, b) in img.pixels.iter().zip(&back.pixels) {
            // sRGB 8-bit steps are at most 1/255 · (dx/dv) ≈ 0.0089 near 1.
            assert!(
                (a.truncate() - b.truncate()).abs().max_element() < 0.005,
                "{a} {b}"
            );
            assert_eq!(b.w, 1.0, "no alpha written, so alpha reads as 1");
        }
        half.pixels[0] = Vec4::new(0.5, 0.5, 0.5, 0.5);
        let opts = PngOptions {
            alpha: true,
            ..opts
        };
        write_png(&half, dir.path().join("h.png"), &opts).unwrap();
        let a = ::image::open(dir.path().join("h.png"))
            .unwrap()
            .into_rgba8();
        assert_eq!(
            a.get_pixel(0, 0).0,
            [188, 188, 188, 128],
            "alpha is not encoded"
        );
    }

    #[test]
    fn nan_is_an_error_naming_the_pixel_and_leaves_no_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("nan.png");
        std::fs::write(&path, b"previous").unwrap();
        let mut img = ramp(4, 4);
        img.set(2, 3, Vec4::new(0.0, f32::NAN, 0.0, 1.0));
        let err = write_png(&img, &path, &PngOptions::default()).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("(2, 3)") && msg.contains("channel G") && msg.contains("nan.png"));
        assert_eq!(std::fs::read(&path).unwrap(), b"previous");
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            1,
            "no temporary left"
        );
    }

    #[test]
    fn bad_sizes_and_bits_are_errors_leaving_no_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.png");
        let mut img = ramp(4, 4);
        img.width = 1 << 30; // claims far more pixels than it holds
        assert!(matches!(
            write_png(&img, &path, &PngOptions::default()),
            Err(ImageError::PixelCount { .. })
        ));
        let empty = Image::new(0, 3, Vec4::ZERO);
        assert!(matches!(
            write_png(&empty, &path, &PngOptions::default()),
            Err(ImageError::Size { .. })
        ));
        let bits = PngOptions {
            bits: 12,
            ..PngOptions::default()
        };
        let msg = write_png(&ramp(2, 2), &path, &bits)
            .unwrap_err()
            .to_string();
        assert!(msg.contains("12 bits"), "{msg}");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn reading_garbage_or_missing_names_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("junk.png");
        std::fs::write(&path, b"not a png").unwrap();
        let msg = read_png(&path, Encoding::Linear).unwrap_err().to_string();
        assert!(
            msg.contains("junk.png") && msg.contains("decoding"),
            "{msg}"
        );
        let msg = read_png(dir.path().join("gone.png"), Encoding::Linear)
            .unwrap_err()
            .to_string();
        assert!(msg.contains("gone.png") && msg.contains("open"), "{msg}");
    }

    #[test]
    fn exposure_and_tonemaps_reach_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.png");
        let img = Image::new(1, 1, Vec4::new(1.0, 0.25, 3.0, 1.0));
        let opts = PngOptions {
            exposure: 1.0,
            tonemap: Tonemap::Reinhard,
            ..PngOptions::default()
        };
        write_png(&img, &path, &opts).unwrap();
        // 2·1 -> 2/3 -> 170; 2·0.25 -> 1/3 -> 85; 2·3 -> 6/7 -> 218.6 -> 219.
        assert_eq!(raw_rgb8(&path), [170, 85, 219]);
    }
}
