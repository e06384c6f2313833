//! The fitted ambient: the constant global ambient `g` (per channel) that brings the local image
//! closest, in least squares, to the global one.
//!
//! Without clamping the local model is linear in `GL_LIGHT_MODEL_AMBIENT`: per pixel
//! `L(g) = L₀ + g·a` where `L₀` is the render with global ambient 0 and `a` the material ambient
//! `K_a` seen at the pixel (the render with global ambient 1 and every other term zero).
//! Minimising `Σ (L₀ + g·a − G)²` over the pixels gives, per channel,
//! `g = Σ a·(G − L₀) / Σ a²`. Pixels with `a = 0` (background, materials without ambient) do not
//! depend on `g` and drop out of both sums; `g` is not constrained to be positive (a negative
//! value says the local image is too bright even without ambient). Clamped renders are not
//! linear in `g`, so the fit runs on HDR renders.

use glam::Vec4;
use serde::Serialize;

use crate::image::Image;
use crate::image::metrics::{MetricError, PerChannel, check_pair, rmse};

/// The result of [`fit_ambient`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AmbientFit {
    /// Fitted global ambient per channel; `None` where no pixel depends on it (`Σ a² = 0`).
    pub ambient: [Option<f64>; 3],
    /// Pixels where some channel of `a` is non-zero.
    pub pixels: usize,
    /// RMSE of the local image `L₀ + g_scene·a` against the global one before the fit.
    #[serde(serialize_with = "super::summary::per_channel")]
    pub rmse_before: PerChannel,
    /// RMSE of the fitted image `L₀ + g·a` (channels without a fit keep `local`).
    #[serde(serialize_with = "super::summary::per_channel")]
    pub rmse_after: PerChannel,
    /// Share of the squared error (all channels) the fit removes, `1 − (after / before)²`:
    /// near 1, a constant ambient explains the global illumination; near 0, it does not.
    pub mse_reduction: f64,
}

/// Solves for `g` given the local render `local` (made with the scene's global ambient
/// `scene_ambient`), the ambient probe `a` and the global image. Returns the fit and the fitted
/// local image `L₀ + g·a` (channels without a fit keep `local`).
pub fn fit_ambient(
    local: &Image,
    scene_ambient: [f64; 3],
    probe: &Image,
    global: &Image,
) -> Result<(AmbientFit, Image), MetricError> {
    check_pair(local, global)?;
    check_pair(probe, global)?;
    let l0 = |p: Vec4, a: Vec4, c: usize| p[c] as f64 - scene_ambient[c] * a[c] as f64;
    let (mut num, mut den) = ([0.0f64; 3], [0.0f64; 3]);
    let mut pixels = 0;
    for ((&l, &a), &g) in local.pixels.iter().zip(&probe.pixels).zip(&global.pixels) {
        if a.truncate() != glam::Vec3::ZERO {
            pixels += 1;
        }
        for c in 0..3 {
            let ac = a[c] as f64;
            num[c] += ac * (g[c] as f64 - l0(l, a, c));
            den[c] += ac * ac;
        }
    }
    let ambient: [Option<f64>; 3] =
        std::array::from_fn(|c| (den[c] > 0.0).then(|| num[c] / den[c]));
    let fitted = Image {
        width: local.width,
        height: local.height,
        pixels: local
            .pixels
            .iter()
            .zip(&probe.pixels)
            .map(|(&l, &a)| {
                let mut out = l;
                for (c, g) in ambient.iter().enumerate() {
                    if let Some(g) = g {
                        out[c] = (l0(l, a, c) + g * a[c] as f64) as f32;
                    }
                }
                out
            })
            .collect(),
    };
    let (rmse_before, rmse_after) = (rmse(local, global)?, rmse(&fitted, global)?);
    let mse_reduction = if rmse_before.all > 0.0 {
        1.0 - (rmse_after.all / rmse_before.all).powi(2)
    } else {
        0.0
    };
    Ok((
        AmbientFit {
            ambient,
            pixels,
            rmse_before,
            rmse_after,
            mse_reduction,
        },
        fitted,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A probe with a few materials, a local image made with ambient 0.2, and a global image
    /// built as `L₀ + g·a` with a known `g` plus a residual orthogonal to `a`.
    #[test]
    fn recovers_a_known_ambient() {
        let (w, h) = (16u32, 12u32);
        let mut probe = Image::new(w, h, Vec4::new(0.0, 0.0, 0.0, 1.0));
        let mut l0 = probe.clone();
        for y in 0..h {
            for x in 0..w {
                if x < 2 {
                    continue; // background: no surface, no ambient
                }
                let ka = [0.2, 0.4, 0.8][(x as usize) % 3];
                probe.set(x, y, Vec4::new(ka, ka * 0.5, 0.3, 1.0));
                let d = 0.05 * (x + y) as f32 / (w + h) as f32;
                l0.set(x, y, Vec4::new(0.1 + d, 0.3, 0.05 + d, 1.0));
            }
        }
        let truth = [0.35, 0.1, 0.6];
        let g_scene = [0.2, 0.2, 0.2];
        let make = |g: [f64; 3]| Image {
            width: w,
            height: h,
            pixels: l0
                .pixels
                .iter()
                .zip(&probe.pixels)
                .map(|(&l, &a)| {
                    let mut p = l;
                    for c in 0..3 {
                        p[c] = (l[c] as f64 + g[c] * a[c] as f64) as f32;
                    }
                    p
                })
                .collect(),
        };
        let local = make(g_scene);
        let global = make(truth);
        let (fit, fitted) = fit_ambient(&local, g_scene, &probe, &global).unwrap();
        for (c, (g, want)) in fit.ambient.iter().zip(truth).enumerate() {
            let g = g.unwrap();
            assert!((g - want).abs() < 1e-5, "channel {c}: {g}");
        }
        assert_eq!(fit.pixels, ((w - 2) * h) as usize);
        assert!(fit.rmse_before.all > 0.01);
        assert!(fit.rmse_after.all < 1e-6, "{:?}", fit.rmse_after);
        assert!(fit.mse_reduction > 0.999_999);
        assert!(fitted.get(5, 5).abs_diff_eq(global.get(5, 5), 1e-6));

        // A residual that does not correlate with `a` leaves g alone and stays as the error.
        let mut noisy = global.clone();
        noisy.pixels[0].x += 0.5; // background pixel: a = 0
        let (fit, _) = fit_ambient(&local, g_scene, &probe, &noisy).unwrap();
        assert!((fit.ambient[0].unwrap() - truth[0]).abs() < 1e-5);
        assert!((fit.rmse_after.r - (0.25f64 / (w * h) as f64).sqrt()).abs() < 1e-6);
    }

    #[test]
    fn no_ambient_anywhere_gives_no_fit() {
        let zero = Image::new(4, 4, Vec4::new(0.0, 0.0, 0.0, 1.0));
        let one = Image::new(4, 4, Vec4::ONE);
        let (fit, fitted) = fit_ambient(&one, [0.2; 3], &zero, &zero).unwrap();
        assert_eq!(fit.ambient, [None, None, None]);
        assert_eq!(fit.pixels, 0);
        assert_eq!(fitted, one);
        assert_eq!(fit.rmse_before, fit.rmse_after);
        assert_eq!(fit.mse_reduction, 0.0);
        assert!(fit_ambient(&one, [0.2; 3], &Image::new(3, 4, Vec4::ZERO), &zero).is_err());
    }
}
