//! Image error metrics between a test image and a reference: RMSE, relative MSE, PSNR, SSIM,
//! FLIP, mean luminance, each with a per-channel breakdown where it has one.
//!
//! Conventions shared by every metric here:
//! - Arguments are `(test, reference)`; the reference is the denominator of relative errors.
//! - Only R, G, B are compared; alpha is ignored. Sums run in `f64`.
//! - Values are the linear values as stored (no clamp, tone map or encoding), except FLIP, which
//!   compares what a display shows (see [`flip`](self::flip::flip)).
//! - Images of different sizes, or with a pixel buffer that does not match the size, are a
//!   [`MetricError`], never a panic. A NaN in either image makes the result NaN, which fails any
//!   threshold test.

mod difference;
mod flip;
mod ssim;

pub use difference::signed_difference;
pub use flip::{Flip, FlipOptions, flip, flip_heatmap};
pub use ssim::{SsimWindow, ssim_luminance, ssim_per_channel};

use super::Image;

/// Why two images could not be compared.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MetricError {
    #[error(
        "image sizes differ: test is {test_width}x{test_height}, reference is {reference_width}x{reference_height}"
    )]
    SizeMismatch {
        test_width: u32,
        test_height: u32,
        reference_width: u32,
        reference_height: u32,
    },
    #[error("an image is {width}x{height} but holds {pixels} pixels")]
    PixelCount {
        width: u32,
        height: u32,
        pixels: usize,
    },
    #[error("the images are empty (0 pixels)")]
    Empty,
    #[error("{width}x{height} is smaller than the {window}x{window} SSIM window")]
    TooSmall {
        width: u32,
        height: u32,
        window: usize,
    },
}

/// A metric for R, G and B separately and for all three together (`all`: see each metric).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerChannel {
    pub r: f64,
    pub g: f64,
    pub b: f64,
    pub all: f64,
}

impl PerChannel {
    fn from_fn(f: impl Fn(usize) -> f64, all: impl Fn([f64; 3]) -> f64) -> Self {
        let c = [f(0), f(1), f(2)];
        Self {
            r: c[0],
            g: c[1],
            b: c[2],
            all: all(c),
        }
    }

    pub fn channels(&self) -> [f64; 3] {
        [self.r, self.g, self.b]
    }
}

/// `ε` in the relative MSE's denominator `b² + ε`; pbrt-v4 uses 0.01, so do we.
pub const RELMSE_EPSILON: f64 = 0.01;

/// Rec. 709 / sRGB primaries luminance weights for linear RGB.
pub const LUMINANCE_WEIGHTS: [f64; 3] = [0.2126, 0.7152, 0.0722];

/// Checks sizes and buffers; returns the pixel count.
pub(crate) fn check_pair(test: &Image, reference: &Image) -> Result<usize, MetricError> {
    for img in [test, reference] {
        if img.pixels.len() as u64 != img.width as u64 * img.height as u64 {
            return Err(MetricError::PixelCount {
                width: img.width,
                height: img.height,
                pixels: img.pixels.len(),
            });
        }
    }
    if (test.width, test.height) != (reference.width, reference.height) {
        return Err(MetricError::SizeMismatch {
            test_width: test.width,
            test_height: test.height,
            reference_width: reference.width,
            reference_height: reference.height,
        });
    }
    if test.pixels.is_empty() {
        return Err(MetricError::Empty);
    }
    Ok(test.pixels.len())
}

/// Mean over pixels of `f(test, reference)` for each channel.
fn channel_means(
    test: &Image,
    reference: &Image,
    f: impl Fn(f64, f64) -> f64,
) -> Result<[f64; 3], MetricError> {
    let n = check_pair(test, reference)? as f64;
    let mut sum = [0.0f64; 3];
    for (a, b) in test.pixels.iter().zip(&reference.pixels) {
        for (c, s) in sum.iter_mut().enumerate() {
            *s += f(a[c] as f64, b[c] as f64);
        }
    }
    Ok(sum.map(|s| s / n))
}

/// Mean squared error; `all` is the mean over the three channels.
pub fn mse(test: &Image, reference: &Image) -> Result<PerChannel, MetricError> {
    let m = channel_means(test, reference, |a, b| (a - b) * (a - b))?;
    Ok(PerChannel::from_fn(|c| m[c], mean3))
}

/// Root mean squared error; `all` is `sqrt` of the MSE over all three channels.
pub fn rmse(test: &Image, reference: &Image) -> Result<PerChannel, MetricError> {
    let m = mse(test, reference)?;
    Ok(PerChannel::from_fn(
        |c| m.channels()[c].sqrt(),
        |_| m.all.sqrt(),
    ))
}

/// Relative MSE as pbrt computes it: mean of `(a − b)² / (b² + ε)` with `b` the reference and
/// `ε` = [`RELMSE_EPSILON`]; `all` is the mean over the three channels.
pub fn relative_mse(test: &Image, reference: &Image) -> Result<PerChannel, MetricError> {
    let m = channel_means(test, reference, |a, b| {
        (a - b) * (a - b) / (b * b + RELMSE_EPSILON)
    })?;
    Ok(PerChannel::from_fn(|c| m[c], mean3))
}

/// Peak signal-to-noise ratio in dB, `10 log10(peak² / MSE)`; `all` uses the MSE over all three
/// channels. Identical images give +∞. Use `peak = 1` for linear images in [0, 1].
pub fn psnr(test: &Image, reference: &Image, peak: f64) -> Result<PerChannel, MetricError> {
    let m = mse(test, reference)?;
    let db = |mse: f64| 10.0 * (peak * peak / mse).log10();
    Ok(PerChannel::from_fn(|c| db(m.channels()[c]), |_| db(m.all)))
}

/// Mean of each channel; `all` is the mean luminance (Rec. 709 weights on linear RGB).
pub fn mean_color(image: &Image) -> Result<PerChannel, MetricError> {
    let m = channel_means(image, image, |a, _| a)?;
    Ok(PerChannel::from_fn(
        |c| m[c],
        |c| c.iter().zip(LUMINANCE_WEIGHTS).map(|(v, w)| v * w).sum(),
    ))
}

/// Mean luminance (Rec. 709 weights on linear RGB).
pub fn mean_luminance(image: &Image) -> Result<f64, MetricError> {
    Ok(mean_color(image)?.all)
}

fn mean3(c: [f64; 3]) -> f64 {
    (c[0] + c[1] + c[2]) / 3.0
}

/// Every metric at once, as `illum compare` reports them.
#[derive(Debug, Clone, PartialEq)]
pub struct Metrics {
    pub rmse: PerChannel,
    pub relative_mse: PerChannel,
    /// With peak 1.
    pub psnr: PerChannel,
    /// Gaussian 11x11 window, per channel (`all` = their mean).
    pub ssim: PerChannel,
    /// FLIP with the default [`FlipOptions`]; the map is dropped here (call [`flip`] for it).
    pub flip_mean: f64,
    pub flip_p50: f64,
    pub flip_p90: f64,
    pub flip_p99: f64,
    pub mean_test: PerChannel,
    pub mean_reference: PerChannel,
}

/// Computes [`Metrics`]. Needs images of at least 11x11 (the SSIM window).
pub fn compare(test: &Image, reference: &Image) -> Result<Metrics, MetricError> {
    let f = flip(test, reference, &FlipOptions::default())?;
    Ok(Metrics {
        rmse: rmse(test, reference)?,
        relative_mse: relative_mse(test, reference)?,
        psnr: psnr(test, reference, 1.0)?,
        ssim: ssim_per_channel(test, reference, SsimWindow::Gaussian11)?,
        flip_mean: f.mean,
        flip_p50: f.p50,
        flip_p90: f.p90,
        flip_p99: f.p99,
        mean_test: mean_color(test)?,
        mean_reference: mean_color(reference)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec4;

    fn constant(v: [f32; 3]) -> Image {
        Image::new(5, 3, Vec4::new(v[0], v[1], v[2], 1.0))
    }

    fn close(a: f64, b: f64) {
        assert!((a - b).abs() <= 1e-9 * b.abs().max(1.0), "{a} vs {b}");
    }

    #[test]
    fn rmse_of_constant_images() {
        let r = rmse(&constant([0.5, 0.25, 1.0]), &constant([0.25, 0.25, 0.5])).unwrap();
        close(r.r, 0.25);
        close(r.g, 0.0);
        close(r.b, 0.5);
        // sqrt((0.0625 + 0 + 0.25) / 3)
        close(r.all, (0.3125f64 / 3.0).sqrt());
    }

    #[test]
    fn rmse_of_a_single_changed_pixel() {
        let reference = constant([0.0; 3]);
        let mut test = reference.clone();
        test.set(4, 2, Vec4::new(1.5, 0.0, 0.0, 1.0));
        // One pixel of 15 off by 1.5: sqrt(1.5² / 15).
        close(rmse(&test, &reference).unwrap().r, (2.25f64 / 15.0).sqrt());
    }

    #[test]
    fn relative_mse_uses_reference_in_denominator() {
        // Dyadic values, exact in f32.
        let m = relative_mse(&constant([0.75, 0.0, 2.0]), &constant([0.25, 0.125, 1.0])).unwrap();
        close(m.r, 0.25 / (0.0625 + 0.01));
        close(m.g, 0.015625 / (0.015625 + 0.01));
        close(m.b, 1.0 / 1.01);
        close(m.all, (m.r + m.g + m.b) / 3.0);
        // Swapping the arguments changes the denominator.
        let swapped =
            relative_mse(&constant([0.25, 0.0, 0.0]), &constant([0.75, 0.0, 0.0])).unwrap();
        close(swapped.r, 0.25 / (0.5625 + 0.01));
    }

    #[test]
    fn psnr_hand_values() {
        // Errors 1/8 and 1/128: MSE 2^-6 and 2^-14 -> 10·log10(2^6) and 10·log10(2^14) dB.
        let p = psnr(&constant([0.625, 0.5078125, 0.5]), &constant([0.5; 3]), 1.0).unwrap();
        close(p.r, 60.0 * 2f64.log10());
        close(p.g, 140.0 * 2f64.log10());
        assert_eq!(p.b, f64::INFINITY);
        let all_mse = (2f64.powi(-6) + 2f64.powi(-14)) / 3.0;
        close(p.all, -10.0 * all_mse.log10());
        // Peak 2 adds 20·log10(2).
        let p2 = psnr(&constant([0.625, 0.5, 0.5]), &constant([0.5; 3]), 2.0).unwrap();
        close(p2.r - p.r, 20.0 * 2f64.log10());
    }

    #[test]
    fn mean_luminance_weights() {
        close(mean_luminance(&constant([1.0, 0.0, 0.0])).unwrap(), 0.2126);
        close(mean_luminance(&constant([1.0, 1.0, 1.0])).unwrap(), 1.0);
        let m = mean_color(&constant([0.5, 0.25, 0.125])).unwrap();
        close(m.g, 0.25);
    }

    #[test]
    fn size_mismatch_and_broken_buffers_are_errors() {
        let a = Image::new(4, 4, Vec4::ZERO);
        let b = Image::new(4, 5, Vec4::ZERO);
        let err = rmse(&a, &b).unwrap_err();
        assert_eq!(
            err.to_string(),
            "image sizes differ: test is 4x4, reference is 4x5"
        );
        assert!(ssim_luminance(&a, &b, SsimWindow::Box8).is_err());
        assert!(flip(&a, &b, &FlipOptions::default()).is_err());
        let mut broken = a.clone();
        broken.pixels.pop();
        assert!(matches!(
            relative_mse(&broken, &a),
            Err(MetricError::PixelCount { .. })
        ));
        let empty = Image::new(0, 0, Vec4::ZERO);
        assert_eq!(mse(&empty, &empty), Err(MetricError::Empty));
    }

    #[test]
    fn nan_propagates() {
        let mut a = constant([0.5; 3]);
        a.pixels[3].x = f32::NAN;
        assert!(rmse(&a, &constant([0.5; 3])).unwrap().all.is_nan());
    }

    #[test]
    fn compare_fills_every_metric() {
        let mut a = Image::new(16, 16, Vec4::new(0.2, 0.4, 0.6, 1.0));
        let b = a.clone();
        a.set(3, 3, Vec4::ONE);
        let m = compare(&a, &b).unwrap();
        assert!(m.rmse.all > 0.0 && m.flip_mean > 0.0 && m.ssim.all < 1.0);
        close(m.rmse.all, rmse(&a, &b).unwrap().all);
        close(m.mean_reference.r, 0.2f32 as f64);
    }
}
