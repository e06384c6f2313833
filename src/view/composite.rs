//! The picture of each view (linear or display values, without the legend) and the window's
//! 8-bit frame with the legend drawn over it.
//!
//! Local and global views are linear and go through the display transform (exposure, tone
//! map) exactly as a PNG does, so the window shows a screenshot's bytes; the difference and
//! FLIP pictures are display values already (the compare report's conventions).

use std::borrow::Cow;

use glam::Vec4;
use rayon::prelude::*;

use super::state::{ViewMode, ViewState};
use crate::image::metrics::{FlipOptions, flip, flip_heatmap, signed_difference};
use crate::image::{DisplayTransform, Encoding, Image, PngOptions, Tonemap};

/// A view's picture and how to turn it into display values. The local and full-resolution
/// global views borrow the renderer's image (a frame copies no image it does not change).
#[derive(Debug, Clone)]
pub struct ViewPicture<'a> {
    pub image: Cow<'a, Image>,
    /// True for linear pictures (display transform applies), false for display values.
    pub linear: bool,
    /// A line for the legend (difference scale, FLIP mean).
    pub note: Option<String>,
}

impl ViewPicture<'_> {
    /// PNG options that write this picture as the window shows it.
    pub fn png_options(&self, state: &ViewState) -> PngOptions {
        if self.linear {
            state.png_options()
        } else {
            PngOptions::default()
        }
    }
}

/// `image` resized to `width` x `height` by nearest neighbour (the tracer's preview); the
/// image itself when it has that size.
pub fn resize_nearest(image: &Image, width: u32, height: u32) -> Cow<'_, Image> {
    if (image.width, image.height) == (width, height) {
        return Cow::Borrowed(image);
    }
    let mut out = Image::new(width, height, Vec4::ZERO);
    if image.width == 0 || image.height == 0 {
        return Cow::Owned(out);
    }
    for y in 0..height {
        let sy = (y as u64 * image.height as u64 / height as u64) as u32;
        for x in 0..width {
            let sx = (x as u64 * image.width as u64 / width as u64) as u32;
            out.set(x, y, image.get(sx, sy));
        }
    }
    Cow::Owned(out)
}

/// The global view's picture at `width` x `height` (the window's, the local image's size):
/// the path tracer's image scaled to it, black until it arrives. It needs no local image.
pub fn global_picture(global: Option<&Image>, width: u32, height: u32) -> ViewPicture<'_> {
    ViewPicture {
        image: global.map_or_else(
            || Cow::Owned(black(width, height)),
            |g| resize_nearest(g, width, height),
        ),
        linear: true,
        note: None,
    }
}

/// An opaque black image: what the views that need the global image show before it.
pub fn black(width: u32, height: u32) -> Image {
    Image::new(width, height, Vec4::new(0.0, 0.0, 0.0, 1.0))
}

/// The picture of `view` from the local image and the path tracer's (if any yet): views that
/// need the global image show black until it arrives.
pub fn view_picture<'a>(
    view: ViewMode,
    split: f32,
    local: &'a Image,
    global: Option<&'a Image>,
) -> ViewPicture<'a> {
    let (w, h) = (local.width, local.height);
    if view == ViewMode::Global {
        return global_picture(global, w, h);
    }
    let global = global.map(|g| resize_nearest(g, w, h));
    let black = || Cow::Owned(black(w, h));
    match view {
        ViewMode::Local => ViewPicture {
            image: Cow::Borrowed(local),
            linear: true,
            note: None,
        },
        ViewMode::Global => global_picture(None, w, h),
        ViewMode::Split => {
            let divider = split_column(split, w);
            let mut image = local.clone();
            if let Some(g) = &global {
                for y in 0..h {
                    for x in divider..w {
                        image.set(x, y, g.get(x, y));
                    }
                }
            }
            ViewPicture {
                image: Cow::Owned(image),
                linear: true,
                note: None,
            }
        }
        ViewMode::Difference => match &global {
            Some(g) => {
                let (image, scale) = signed_difference(g, local, None)
                    .map(|(d, scale)| (Cow::Owned(d), scale))
                    .unwrap_or_else(|_| (black(), 0.0));
                ViewPicture {
                    image,
                    linear: false,
                    note: Some(format!("global - local, full red/blue = {scale:.3}")),
                }
            }
            None => ViewPicture {
                image: black(),
                linear: false,
                note: None,
            },
        },
        ViewMode::Flip => match &global {
            Some(g) => match flip(local, g, &FlipOptions::default()) {
                Ok(f) => ViewPicture {
                    image: Cow::Owned(flip_heatmap(&f.map)),
                    linear: false,
                    note: Some(format!("FLIP mean {:.4}", f.mean)),
                },
                Err(_) => ViewPicture {
                    image: black(),
                    linear: false,
                    note: None,
                },
            },
            None => ViewPicture {
                image: black(),
                linear: false,
                note: None,
            },
        },
    }
}

/// First column of the global side for a divider at `split` (0..1).
pub fn split_column(split: f32, width: u32) -> u32 {
    ((split.clamp(0.0, 1.0) * width as f32).round() as u32).min(width)
}

/// 8-bit RGBA of `image`, as the 8-bit PNG writer quantises it (the same float operations as
/// [`DisplayTransform::apply`], with a fast path for the default clamp and linear encoding),
/// the pixels shared out over rayon's threads.
pub fn to_rgba8(image: &Image, display: &DisplayTransform) -> Vec<u8> {
    let mut out = vec![255u8; image.pixels.len() * 4];
    if display.tonemap == Tonemap::Clamp && display.encoding == Encoding::Linear {
        let scale = display.exposure.exp2();
        let q = |x: f32| {
            let t = x * scale;
            let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
            round_0_255(t * 255.0)
        };
        out.par_chunks_exact_mut(4)
            .zip(&image.pixels)
            .with_min_len(4096)
            .for_each(|(o, p)| {
                o[0] = q(p.x);
                o[1] = q(p.y);
                o[2] = q(p.z);
            });
    } else {
        out.par_chunks_exact_mut(4)
            .zip(&image.pixels)
            .with_min_len(4096)
            .for_each(|(o, p)| {
                let d = display.apply(p.truncate());
                o[..3].copy_from_slice(&[d.x, d.y, d.z].map(|v| (v * 255.0).round() as u8));
            });
    }
    out
}

/// What [`to_rgba8`] gives for [`resize_nearest`]`(image, width, height)`, byte for byte, at
/// the cost of the small image: the tracer's preview (160×90 or 320×180 for a 1280×720
/// window) is display-transformed and quantised once, then its pixels are replicated
/// (nearest, the same source pixel for each target pixel as [`resize_nearest`]), the rows
/// shared out over rayon's threads.
pub fn to_rgba8_scaled(
    image: &Image,
    display: &DisplayTransform,
    width: u32,
    height: u32,
) -> Vec<u8> {
    if (image.width, image.height) == (width, height) || image.width == 0 || image.height == 0 {
        return to_rgba8(&resize_nearest(image, width, height), display);
    }
    let small = to_rgba8(image, display);
    let columns: Vec<usize> = (0..width as u64)
        .map(|x| (x * image.width as u64 / width as u64) as usize * 4)
        .collect();
    let mut out = vec![0u8; width as usize * height as usize * 4];
    out.par_chunks_exact_mut(width as usize * 4)
        .enumerate()
        .for_each(|(y, row)| {
            let sy = (y as u64 * image.height as u64 / height as u64) as usize;
            let source = &small[sy * image.width as usize * 4..][..image.width as usize * 4];
            for (o, &sx) in row.chunks_exact_mut(4).zip(&columns) {
                o.copy_from_slice(&source[sx..sx + 4]);
            }
        });
    out
}

/// `v.round() as u8` for `v` in [0, 255], without the call to `roundf` (which x86-64 has no
/// instruction for, so the loop above could not vectorise). `v + 0.5` is exact for every `v`
/// in the range except `0.5 - 2⁻²⁵`, the largest float below one half, where it rounds up to
/// 1; so truncating it rounds half away from zero as `round` does once values below one half
/// go to 0.
fn round_0_255(v: f32) -> u8 {
    if v < 0.5 { 0 } else { (v + 0.5) as u8 }
}

/// Pixel rows per legend line (8 of glyph, 2 of gap).
const LINE_HEIGHT: u32 = 10;

/// Where the legend of `lines` goes in a `width` x `height` frame whose columns before `left`
/// are covered: its first column, width and height from row 0. [`draw_overlay`] reads and
/// writes no pixel outside it (except the divider), so drawing it into a frame of just that
/// band (`left` 0) gives the same bytes there.
pub fn legend_band(
    lines: &[(String, [u8; 3])],
    width: u32,
    height: u32,
    left: u32,
) -> (u32, u32, u32) {
    let left = left.min(width);
    let band_h = (lines.len() as u32 * LINE_HEIGHT + 4).min(height);
    let band_w = lines
        .iter()
        .map(|(l, _)| l.chars().count() as u32 * 8 + 8)
        .max()
        .unwrap_or(0)
        .min(width - left);
    (left, band_w, band_h)
}

/// Draws the legend lines over the top-left of the frame on a darkened band (from column
/// `left`, so that an open editing panel does not hide it), and the split divider when there
/// is one.
pub fn draw_overlay(
    frame: &mut [u8],
    width: u32,
    height: u32,
    lines: &[(String, [u8; 3])],
    left: u32,
    divider: Option<u32>,
) {
    let (left, band_w, band_h) = legend_band(lines, width, height, left);
    let line_h = LINE_HEIGHT;
    for y in 0..band_h {
        for x in left..left + band_w {
            let i = ((y * width + x) * 4) as usize;
            for c in 0..3 {
                frame[i + c] /= 3;
            }
        }
    }
    for (row, (text, color)) in lines.iter().enumerate() {
        let y0 = 2 + row as u32 * line_h;
        for (k, ch) in text.chars().enumerate() {
            let Some(glyph) = font8x8::legacy::BASIC_LEGACY.get(ch as usize) else {
                continue;
            };
            let x0 = left + 4 + k as u32 * 8;
            for (gy, bits) in glyph.iter().enumerate() {
                for gx in 0..8u32 {
                    if bits >> gx & 1 == 0 {
                        continue;
                    }
                    let (x, y) = (x0 + gx, y0 + gy as u32);
                    if x < width && y < height {
                        let i = ((y * width + x) * 4) as usize;
                        frame[i..i + 3].copy_from_slice(color);
                    }
                }
            }
        }
    }
    if let Some(x) = divider.filter(|&x| x < width) {
        for y in 0..height {
            let i = ((y * width + x) * 4) as usize;
            frame[i..i + 3].copy_from_slice(&[255, 255, 255]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flat(w: u32, h: u32, v: f32) -> Image {
        Image::new(w, h, Vec4::new(v, v, v, 1.0))
    }

    #[test]
    fn split_shows_local_left_and_global_right() {
        let local = flat(10, 2, 0.25);
        let global = flat(5, 1, 0.75);
        let p = view_picture(ViewMode::Split, 0.3, &local, Some(&global));
        assert_eq!(p.image.get(2, 1).x, 0.25);
        assert_eq!(p.image.get(3, 1).x, 0.75);
        assert_eq!(p.image.get(9, 0).x, 0.75);
    }

    #[test]
    fn the_frame_quantises_as_the_png_writer() {
        let img = flat(1, 1, 0.5);
        let bytes = to_rgba8(&img, &DisplayTransform::default());
        assert_eq!(bytes, vec![128, 128, 128, 255]);
        // The fast path and the general one agree on every 16-bit value and some outside.
        let values: Vec<f32> = (0..=65535)
            .map(|i| i as f32 / 65535.0)
            .chain([-1.0, 2.0, f32::NAN, f32::INFINITY, 0.5 / 255.0, 1.5 / 255.0])
            .collect();
        let img = Image {
            width: values.len() as u32,
            height: 1,
            pixels: values
                .iter()
                .map(|&v| Vec4::new(v, v * 0.7, v * 1.3, 1.0))
                .collect(),
        };
        for exposure in [0.0, 0.5, -1.25] {
            let d = DisplayTransform {
                exposure,
                ..DisplayTransform::default()
            };
            let general: Vec<u8> = img
                .pixels
                .iter()
                .flat_map(|p| {
                    let v = d.apply(p.truncate());
                    [v.x, v.y, v.z]
                        .map(|c| (c * 255.0).round() as u8)
                        .into_iter()
                        .chain([255])
                })
                .collect();
            assert!(to_rgba8(&img, &d) == general, "exposure {exposure}");
        }
    }

    #[test]
    fn rounding_without_roundf_is_round() {
        // Every half-integer and integer with the floats next to them, and a dense sweep.
        let mut values = vec![0.5 - 2f32.powi(-25), 0.5 - 2f32.powi(-24)];
        for n in 0..=255 {
            for centre in [n as f32, n as f32 + 0.5] {
                let mut v = centre;
                for _ in 0..4 {
                    v = f32::from_bits(v.to_bits().saturating_sub(1));
                }
                for _ in 0..9 {
                    values.push(v);
                    v = f32::from_bits(v.to_bits() + 1);
                }
            }
        }
        values.extend((0..=1_000_000).map(|i| i as f32 * 255.0 / 1e6));
        for v in values.into_iter().filter(|v| (0.0..=255.0).contains(v)) {
            assert_eq!(round_0_255(v), v.round() as u8, "{v:e}");
        }
    }

    #[test]
    fn the_legend_drawn_into_its_band_alone_matches_the_whole_frame() {
        // What the window shows when the local view goes to it on the GPU: only the band is
        // composed on the CPU and copied over the blitted frame.
        let (w, h) = (120, 40);
        let pixels = (0..w * h)
            .map(|i| {
                let v = (i % 251) as f32 / 250.0;
                Vec4::new(v, 1.0 - v, (i % 7) as f32 / 6.0, 1.0)
            })
            .collect();
        let image = Image {
            width: w,
            height: h,
            pixels,
        };
        let lines = vec![
            ("view: local".to_string(), [230, 230, 230]),
            (
                "a line longer than the frame is wide".to_string(),
                [255, 120, 120],
            ),
            ("x".to_string(), [180, 180, 180]),
        ];
        let display = DisplayTransform::default();
        for left in [0, 17, 119, 200] {
            let mut whole = to_rgba8(&image, &display);
            draw_overlay(&mut whole, w, h, &lines, left, None);
            let (x0, bw, bh) = legend_band(&lines, w, h, left);
            assert_eq!(bh, (3 * 10 + 4).min(h));
            let mut band = Image::new(bw, bh, Vec4::ZERO);
            for y in 0..bh {
                for x in 0..bw {
                    band.set(x, y, image.get(x0 + x, y));
                }
            }
            let mut patch = to_rgba8(&band, &display);
            draw_overlay(&mut patch, bw, bh, &lines, 0, None);
            let mut composed = to_rgba8(&image, &display);
            for y in 0..bh {
                let (from, to) = (
                    ((y * w + x0) * 4) as usize,
                    ((y * w + x0 + bw) * 4) as usize,
                );
                composed[from..to]
                    .copy_from_slice(&patch[(y * bw * 4) as usize..((y + 1) * bw * 4) as usize]);
            }
            assert!(composed == whole, "left {left}");
            assert!(
                left >= w || whole != to_rgba8(&image, &display),
                "left {left}"
            );
        }
    }

    #[test]
    fn a_scaled_preview_quantised_once_matches_the_scaled_image_quantised() {
        // A 7x5 image with values around every tone map's knee, above one and NaN, scaled up
        // by non-integer factors as well as the preview's own (1/4, 1/8) and down.
        let (w, h) = (7, 5);
        let pixels = (0..w * h)
            .map(|i| {
                let v = i as f32 / 9.0;
                match i {
                    3 => Vec4::new(f32::NAN, 0.5, -0.25, 1.0),
                    _ => Vec4::new(v, v * 0.37, 1.0 - v * 0.2, 1.0),
                }
            })
            .collect();
        let image = Image {
            width: w,
            height: h,
            pixels,
        };
        for tonemap in [Tonemap::Clamp, Tonemap::Reinhard, Tonemap::Aces] {
            for encoding in [Encoding::Linear, Encoding::Srgb] {
                for exposure in [0.0, 1.5, -0.75] {
                    let d = DisplayTransform {
                        exposure,
                        tonemap,
                        encoding,
                    };
                    for (tw, th) in [(28, 20), (56, 40), (30, 11), (7, 5), (3, 2)] {
                        let old = to_rgba8(&resize_nearest(&image, tw, th), &d);
                        assert!(
                            to_rgba8_scaled(&image, &d, tw, th) == old,
                            "{d:?} {tw}x{th}"
                        );
                    }
                }
            }
        }
        // The view's black before the first image.
        let d = DisplayTransform::default();
        assert_eq!(
            to_rgba8_scaled(&black(1, 1), &d, 4, 3),
            to_rgba8(&black(4, 3), &d)
        );
    }

    #[test]
    fn difference_is_red_where_global_is_brighter() {
        let local = flat(2, 1, 0.25);
        let mut global = flat(2, 1, 0.25);
        global.set(1, 0, Vec4::new(0.5, 0.5, 0.5, 1.0));
        let p = view_picture(ViewMode::Difference, 0.5, &local, Some(&global));
        assert!(!p.linear);
        assert_eq!(p.image.get(0, 0).truncate(), glam::Vec3::ZERO);
        assert_eq!(p.image.get(1, 0).x, 1.0);
    }
}
