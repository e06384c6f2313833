//! The film: per-pixel running sums of radiance (f64, with squares for the variance) and of the
//! first-hit AOVs, the image-mean error estimate, and conversion to an [`Image`] with layers.
//!
//! Every pixel accumulates its samples in sample-index order, whatever thread does the work, so
//! the sums, and hence the image, are bit-identical for any thread count and tile order.

use glam::{Vec3, Vec4};

use super::integrator::PathSample;
use super::lights::luminance;
use crate::image::{Image, Layer, Rendered};

#[derive(Debug, Clone, Copy, Default)]
pub struct Pixel {
    pub sum: [f64; 3],
    pub sum_sq: [f64; 3],
    pub lum_sq: f64,
    pub direct: Vec3,
    pub albedo: Vec3,
    pub normal: Vec3,
    pub depth: f32,
    pub coverage: f32,
    pub count: u32,
}

impl Pixel {
    pub fn add(&mut self, s: &PathSample, alpha_miss: f32) {
        let r = s.radiance;
        for c in 0..3 {
            self.sum[c] += r[c] as f64;
            self.sum_sq[c] += (r[c] as f64) * (r[c] as f64);
        }
        let l = luminance(r) as f64;
        self.lum_sq += l * l;
        self.direct += s.direct;
        self.albedo += s.albedo;
        self.normal += s.normal;
        self.depth += s.depth;
        self.coverage += if s.hit { 1.0 } else { alpha_miss };
        self.count += 1;
    }

    pub fn mean(&self) -> [f64; 3] {
        let n = self.count.max(1) as f64;
        self.sum.map(|s| s / n)
    }

    /// Unbiased variance of one sample, per channel (0 below two samples). The variance of the
    /// pixel's mean is this over the sample count.
    pub fn sample_variance(&self) -> [f64; 3] {
        let n = self.count as f64;
        if self.count < 2 {
            return [0.0; 3];
        }
        std::array::from_fn(|c| {
            let m = self.sum[c] / n;
            (self.sum_sq[c] / n - m * m).max(0.0) * n / (n - 1.0)
        })
    }

    /// Variance of the pixel's mean luminance.
    pub fn lum_variance_of_mean(&self) -> f64 {
        let n = self.count as f64;
        if self.count < 2 {
            return 0.0;
        }
        let w = [0.2126, 0.7152, 0.0722];
        let m: f64 = (0..3).map(|c| w[c] * self.sum[c] / n).sum();
        ((self.lum_sq / n - m * m).max(0.0) * n / (n - 1.0)) / n
    }
}

pub struct Film {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<Pixel>,
}

impl Film {
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            pixels: vec![Pixel::default(); width as usize * height as usize],
        }
    }

    /// Relative standard error of the image's mean luminance:
    /// `sqrt(Σ Var(pixel mean)) / N / mean` (pixels are independent); infinite (unknown) while
    /// some pixel has fewer than two samples.
    pub fn relative_error(&self) -> f64 {
        if self.pixels.iter().any(|p| p.count < 2) {
            return f64::INFINITY;
        }
        let n = self.pixels.len() as f64;
        let (mut mean, mut var) = (0.0, 0.0);
        let w = [0.2126, 0.7152, 0.0722];
        for p in &self.pixels {
            let m = p.mean();
            mean += (0..3).map(|c| w[c] * m[c]).sum::<f64>();
            var += p.lum_variance_of_mean();
        }
        mean /= n;
        if mean <= 0.0 {
            return if var > 0.0 { f64::INFINITY } else { 0.0 };
        }
        var.sqrt() / n / mean
    }

    pub fn spp_range(&self) -> (u32, u32, f64) {
        let min = self.pixels.iter().map(|p| p.count).min().unwrap_or(0);
        let max = self.pixels.iter().map(|p| p.count).max().unwrap_or(0);
        let sum: f64 = self.pixels.iter().map(|p| p.count as f64).sum();
        (min, max, sum / self.pixels.len().max(1) as f64)
    }

    /// The colour image and the AOV layers: direct, indirect, albedo, normal, depth, variance
    /// (of one sample, as [`crate::testing::VARIANCE_LAYER`] wants it) and sample count.
    pub fn to_rendered(&self) -> Rendered {
        let n = self.pixels.len();
        let mut color = Image::new(self.width, self.height, Vec4::ZERO);
        let rgb = |name: &str, ch: [&str; 3]| Layer {
            name: name.to_string(),
            channels: ch.iter().map(|c| c.to_string()).collect(),
            data: Vec::with_capacity(3 * n),
        };
        let mut direct = rgb("direct", ["R", "G", "B"]);
        let mut indirect = rgb("indirect", ["R", "G", "B"]);
        let mut albedo = rgb("albedo", ["R", "G", "B"]);
        let mut normal = rgb("normal", ["X", "Y", "Z"]);
        let mut variance = rgb("variance", ["R", "G", "B"]);
        let one = |name: &str, ch: &str| Layer {
            name: name.to_string(),
            channels: vec![ch.to_string()],
            data: Vec::with_capacity(n),
        };
        let mut depth = one("depth", "Z");
        let mut count = one("samples", "Y");
        for (i, p) in self.pixels.iter().enumerate() {
            let k = 1.0 / p.count.max(1) as f32;
            let m = p.mean().map(|v| v as f32);
            let alpha = p.coverage * k;
            color.pixels[i] = Vec4::new(m[0], m[1], m[2], if p.count == 0 { 0.0 } else { alpha });
            let d = p.direct * k;
            direct.data.extend_from_slice(&d.to_array());
            indirect
                .data
                .extend_from_slice(&(Vec3::from(m) - d).to_array());
            albedo.data.extend_from_slice(&(p.albedo * k).to_array());
            normal
                .data
                .extend_from_slice(&p.normal.normalize_or_zero().to_array());
            variance
                .data
                .extend(p.sample_variance().iter().map(|&v| v as f32));
            depth.data.push(p.depth * k);
            count.data.push(p.count as f32);
        }
        Rendered {
            color,
            layers: vec![direct, indirect, albedo, normal, depth, variance, count],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The `variance` layer holds the unbiased variance of one sample (what
    /// `crate::testing::VARIANCE_LAYER` means), not the variance of the pixel's mean.
    #[test]
    fn variance_layer_is_per_sample() {
        let mut film = Film::new(1, 1);
        for r in [1.0f32, 2.0, 4.0, 5.0] {
            let s = PathSample {
                radiance: Vec3::new(r, 2.0 * r, 0.0),
                hit: true,
                ..PathSample::default()
            };
            film.pixels[0].add(&s, 0.0);
        }
        let out = film.to_rendered();
        let layer = |name: &str| &out.layers.iter().find(|l| l.name == name).unwrap().data;
        // Samples 1, 2, 4, 5: mean 3, unbiased variance 10 / 3.
        let v = layer(crate::testing::VARIANCE_LAYER);
        assert!((v[0] - 10.0 / 3.0).abs() < 1e-5, "{v:?}");
        assert!((v[1] - 40.0 / 3.0).abs() < 1e-4, "{v:?}");
        assert_eq!(v[2], 0.0);
        assert_eq!(layer(crate::testing::SAMPLES_LAYER), &vec![4.0]);
        assert!(
            (film.pixels[0].lum_variance_of_mean()
                - 10.0 / 3.0 / 4.0 * (0.2126f64 + 2.0 * 0.7152).powi(2))
            .abs()
                < 1e-4
        );
    }
}
