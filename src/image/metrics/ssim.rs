//! SSIM, the structural similarity index of Wang, Bovik, Sheikh and Simoncelli 2004
//! ("Image quality assessment: from error visibility to structural similarity", IEEE TIP 13(4)).
//!
//! For each window position, with weighted means μ, variances σ² and covariance σ_ab:
//! `SSIM = (2 μa μb + C1)(2 σab + C2) / ((μa² + μb² + C1)(σa² + σb² + C2))`,
//! `C1 = (0.01 L)²`, `C2 = (0.03 L)²` with dynamic range L = 1 (linear values in [0, 1]; HDR
//! images should be tone mapped first). The result is the mean over every window position that
//! lies wholly inside the image (the "valid" region, as the authors' `ssim.m` does), stepping one
//! pixel at a time. Values are compared as stored, linear.

use super::{Image, LUMINANCE_WEIGHTS, MetricError, PerChannel, check_pair};

const C1: f64 = 0.01 * 0.01;
const C2: f64 = 0.03 * 0.03;

/// The SSIM window.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SsimWindow {
    /// 11x11 circular-symmetric Gaussian, σ = 1.5, normalised: the paper's recommended window.
    #[default]
    Gaussian11,
    /// 8x8 uniform window: the paper's first, simpler variant.
    Box8,
}

impl SsimWindow {
    /// The separable 1-D weights (sum 1); the 2-D window is their outer product.
    fn weights(self) -> Vec<f64> {
        let raw: Vec<f64> = match self {
            SsimWindow::Gaussian11 => (-5..=5)
                .map(|i| (-(i as f64).powi(2) / (2.0 * 1.5 * 1.5)).exp())
                .collect(),
            SsimWindow::Box8 => vec![1.0; 8],
        };
        let sum: f64 = raw.iter().sum();
        raw.into_iter().map(|w| w / sum).collect()
    }
}

/// SSIM of the Rec. 709 luminance of the two images (one grey channel).
pub fn ssim_luminance(
    test: &Image,
    reference: &Image,
    window: SsimWindow,
) -> Result<f64, MetricError> {
    check_pair(test, reference)?;
    let grey = |img: &Image| -> Vec<f64> {
        img.pixels
            .iter()
            .map(|p| (0..3).map(|c| p[c] as f64 * LUMINANCE_WEIGHTS[c]).sum())
            .collect()
    };
    ssim_plane(
        &grey(test),
        &grey(reference),
        test.width,
        test.height,
        window,
    )
}

/// SSIM of R, G and B separately; `all` is their mean.
pub fn ssim_per_channel(
    test: &Image,
    reference: &Image,
    window: SsimWindow,
) -> Result<PerChannel, MetricError> {
    check_pair(test, reference)?;
    let plane =
        |img: &Image, c: usize| -> Vec<f64> { img.pixels.iter().map(|p| p[c] as f64).collect() };
    let mut s = [0.0; 3];
    for (c, v) in s.iter_mut().enumerate() {
        *v = ssim_plane(
            &plane(test, c),
            &plane(reference, c),
            test.width,
            test.height,
            window,
        )?;
    }
    Ok(PerChannel {
        r: s[0],
        g: s[1],
        b: s[2],
        all: (s[0] + s[1] + s[2]) / 3.0,
    })
}

fn ssim_plane(
    a: &[f64],
    b: &[f64],
    width: u32,
    height: u32,
    window: SsimWindow,
) -> Result<f64, MetricError> {
    let weights = window.weights();
    let k = weights.len();
    let (w, h) = (width as usize, height as usize);
    if w < k || h < k {
        return Err(MetricError::TooSmall {
            width,
            height,
            window: k,
        });
    }
    let product = |f: &dyn Fn(usize) -> f64| (0..a.len()).map(f).collect::<Vec<_>>();
    let mu_a = filter_valid(a, w, h, &weights);
    let mu_b = filter_valid(b, w, h, &weights);
    let aa = filter_valid(&product(&|i| a[i] * a[i]), w, h, &weights);
    let bb = filter_valid(&product(&|i| b[i] * b[i]), w, h, &weights);
    let ab = filter_valid(&product(&|i| a[i] * b[i]), w, h, &weights);
    let mut sum = 0.0;
    for i in 0..mu_a.len() {
        let (ma, mb) = (mu_a[i], mu_b[i]);
        let var_a = aa[i] - ma * ma;
        let var_b = bb[i] - mb * mb;
        let cov = ab[i] - ma * mb;
        sum += (2.0 * ma * mb + C1) * (2.0 * cov + C2)
            / ((ma * ma + mb * mb + C1) * (var_a + var_b + C2));
    }
    Ok(sum / mu_a.len() as f64)
}

/// Separable weighted sum over every window wholly inside the plane: output is
/// `(w − k + 1) x (h − k + 1)`.
fn filter_valid(plane: &[f64], w: usize, h: usize, weights: &[f64]) -> Vec<f64> {
    let k = weights.len();
    let (ow, oh) = (w - k + 1, h - k + 1);
    let mut rows = vec![0.0; ow * h];
    for y in 0..h {
        for x in 0..ow {
            let row = &plane[y * w + x..y * w + x + k];
            rows[y * ow + x] = row.iter().zip(weights).map(|(v, w)| v * w).sum();
        }
    }
    let mut out = vec![0.0; ow * oh];
    for y in 0..oh {
        for x in 0..ow {
            out[y * ow + x] = (0..k).map(|j| rows[(y + j) * ow + x] * weights[j]).sum();
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec4;

    /// A deterministic pseudo-random image (SplitMix64).
    fn noise(width: u32, height: u32, seed: u64) -> Image {
        let mut state = seed;
        let mut next = move || {
            state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
        };
        let mut img = Image::new(width, height, Vec4::ONE);
        for p in &mut img.pixels {
            *p = Vec4::new(next(), next(), next(), 1.0);
        }
        img
    }

    /// SSIM straight from the definition: every window, 2-D weights, no separable filter.
    fn brute_force(a: &[f64], b: &[f64], w: usize, h: usize, window: SsimWindow) -> f64 {
        let w1 = window.weights();
        let k = w1.len();
        let mut total = 0.0;
        let mut count = 0;
        for y0 in 0..=h - k {
            for x0 in 0..=w - k {
                let (mut ma, mut mb) = (0.0, 0.0);
                for j in 0..k {
                    for i in 0..k {
                        let p = (y0 + j) * w + x0 + i;
                        ma += w1[i] * w1[j] * a[p];
                        mb += w1[i] * w1[j] * b[p];
                    }
                }
                let (mut va, mut vb, mut cov) = (0.0, 0.0, 0.0);
                for j in 0..k {
                    for i in 0..k {
                        let p = (y0 + j) * w + x0 + i;
                        va += w1[i] * w1[j] * (a[p] - ma).powi(2);
                        vb += w1[i] * w1[j] * (b[p] - mb).powi(2);
                        cov += w1[i] * w1[j] * (a[p] - ma) * (b[p] - mb);
                    }
                }
                total += (2.0 * ma * mb + C1) * (2.0 * cov + C2)
                    / ((ma * ma + mb * mb + C1) * (va + vb + C2));
                count += 1;
            }
        }
        total / count as f64
    }

    #[test]
    fn identical_images_give_one() {
        let img = noise(20, 14, 1);
        for window in [SsimWindow::Gaussian11, SsimWindow::Box8] {
            assert!((ssim_luminance(&img, &img, window).unwrap() - 1.0).abs() < 1e-12);
            assert!((ssim_per_channel(&img, &img, window).unwrap().all - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn constant_images_hand_value() {
        // σ = 0 everywhere: SSIM = (2·0.5·0.25 + C1) / (0.25 + 0.0625 + C1).
        let a = Image::new(12, 12, Vec4::new(0.5, 0.5, 0.5, 1.0));
        let b = Image::new(12, 12, Vec4::new(0.25, 0.25, 0.25, 1.0));
        let expected = (0.25 + C1) / (0.3125 + C1);
        let s = ssim_per_channel(&a, &b, SsimWindow::Gaussian11).unwrap();
        assert!((s.r - expected).abs() < 1e-12, "{} vs {expected}", s.r);
        assert!((ssim_luminance(&a, &b, SsimWindow::Box8).unwrap() - expected).abs() < 1e-12);
    }

    #[test]
    fn separable_filter_matches_the_definition() {
        let (a, b) = (noise(17, 13, 2), noise(17, 13, 3));
        for window in [SsimWindow::Gaussian11, SsimWindow::Box8] {
            let pa: Vec<f64> = a.pixels.iter().map(|p| p.y as f64).collect();
            let pb: Vec<f64> = b.pixels.iter().map(|p| p.y as f64).collect();
            let expected = brute_force(&pa, &pb, 17, 13, window);
            let got = ssim_per_channel(&a, &b, window).unwrap().g;
            assert!(
                (got - expected).abs() < 1e-10,
                "{window:?}: {got} vs {expected}"
            );
            assert!(
                got < 0.2,
                "independent noise is structurally dissimilar: {got}"
            );
        }
    }

    #[test]
    fn too_small_for_the_window() {
        let a = Image::new(10, 30, Vec4::ONE);
        let err = ssim_luminance(&a, &a, SsimWindow::Gaussian11).unwrap_err();
        assert_eq!(
            err.to_string(),
            "10x30 is smaller than the 11x11 SSIM window"
        );
        assert!(ssim_luminance(&a, &a, SsimWindow::Box8).is_ok());
    }
}
