//! The film: per-pixel running sums of radiance (f64, with the luminance's square for the error
//! estimate), and only where they will be used, per-channel squares (the variance layer and
//! error-driven allocation) and the first-hit AOVs; the image-mean error estimate; conversion to
//! an [`Image`] with layers.
//!
//! Every pixel accumulates its samples in sample-index order, whatever thread does the work, so
//! the sums, and hence the image, are bit-identical for any thread count and tile order. A pixel
//! holds a contiguous prefix `0..count` of its sample indices, also when a render stops in the
//! middle of a pass, so its mean is over its own count.
//!
//! Memory per pixel: [`Pixel`] 40 bytes always; [`SumSq`] 24 when kept; [`Aov`] 56 when kept
//! (see [`FilmLayers`]); 120 in all with every layer (104 of film and 84 of output before).

use glam::{DMat4, DVec3, Vec3, Vec4};

#[cfg(test)]
use super::integrator::PathSample;
use super::sums::Sums;
use crate::image::{Image, Layer, Rendered};

/// What every pixel keeps: the sums the colour, alpha and the error estimate need.
#[derive(Debug, Clone, Copy, Default)]
pub struct Pixel {
    pub sum: [f64; 3],
    pub lum_sq: f64,
    pub count: u32,
    /// Samples whose camera path hit a surface; the others see the background's alpha.
    pub hits: u32,
}

/// Per-channel sums of squared radiance.
pub type SumSq = [f64; 3];

/// Sums of the first-hit AOVs. `direct` is f64 so that emission near `f32::MAX` cannot make
/// the sum infinite.
#[derive(Debug, Clone, Copy, Default)]
pub struct Aov {
    pub direct: [f64; 3],
    pub albedo: Vec3,
    pub normal: Vec3,
    pub position: Vec3,
    pub depth: f32,
}

/// Which optional sums the film keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FilmLayers {
    /// Per-channel squares: for the `variance` layer or for error-driven allocation.
    pub sum_sq: bool,
    /// The AOV layers (direct, indirect, albedo, normal, depth, variance, samples) are wanted.
    pub aovs: bool,
}

impl FilmLayers {
    /// Bytes of film per pixel.
    pub fn film_bytes(self) -> usize {
        size_of::<Pixel>()
            + if self.sum_sq { size_of::<SumSq>() } else { 0 }
            + if self.aovs { size_of::<Aov>() } else { 0 }
    }

    /// Bytes per pixel of the [`Rendered`] output: RGBA f32, and 26 f32 channels of layers.
    pub fn output_bytes(self) -> usize {
        size_of::<Vec4>() + if self.aovs { 26 * size_of::<f32>() } else { 0 }
    }
}

impl Pixel {
    pub fn mean(&self) -> [f64; 3] {
        let n = self.count.max(1) as f64;
        self.sum.map(|s| s / n)
    }

    /// Unbiased variance of one sample, per channel, from this pixel's squares (0 below two
    /// samples). The variance of the pixel's mean is this over the sample count.
    pub fn sample_variance(&self, sum_sq: &SumSq) -> [f64; 3] {
        let n = self.count as f64;
        if self.count < 2 {
            return [0.0; 3];
        }
        std::array::from_fn(|c| {
            let m = self.sum[c] / n;
            (sum_sq[c] / n - m * m).max(0.0) * n / (n - 1.0)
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

/// A run of consecutive pixels of the film, for one worker.
pub struct Tile<'a> {
    /// Linear index of the first pixel.
    pub first: usize,
    pub pixels: &'a mut [Pixel],
    sum_sq: &'a mut [SumSq],
    aovs: &'a mut [Aov],
}

impl Tile<'_> {
    /// Adds one sample to the tile's pixel `k` (a leaf added to its running value).
    #[cfg(test)]
    pub fn add(&mut self, k: usize, s: &PathSample) {
        self.add_sums(k, &Sums::leaf(s));
    }

    /// Adds `s` to the tile's pixel `k`, field by field ([`Sums::combine`] with the pixel's
    /// running value on the left); the sums the film does not keep are left out.
    pub fn add_sums(&mut self, k: usize, s: &Sums) {
        let p = &mut self.pixels[k];
        for (a, b) in p.sum.iter_mut().zip(s.sum) {
            *a += b;
        }
        p.lum_sq += s.lum_sq;
        p.count += s.count;
        p.hits += s.hits;
        if let Some(q) = self.sum_sq.get_mut(k) {
            for (a, b) in q.iter_mut().zip(s.sum_sq) {
                *a += b;
            }
        }
        if let Some(a) = self.aovs.get_mut(k) {
            for (d, b) in a.direct.iter_mut().zip(s.direct) {
                *d += b;
            }
            a.albedo += s.albedo;
            a.normal += s.normal;
            a.position += s.position;
            a.depth += s.depth;
        }
    }
}

pub struct Film {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<Pixel>,
    /// One per pixel, or empty when not kept.
    pub sum_sq: Vec<SumSq>,
    /// One per pixel, or empty when not kept.
    pub aovs: Vec<Aov>,
}

/// Plain sums whose all-zero bytes are their `Default` (floats 0.0, integers 0, no padding
/// that matters, no pointers): what [`zeroed`] may hand out without writing them.
///
/// # Safety
/// Every field is a float or an integer (or an array or struct of them) and `Default` is zero.
unsafe trait ZeroIsDefault: Default + Copy {}

// SAFETY: f64, u32 fields, defaults 0.
unsafe impl ZeroIsDefault for Pixel {}
// SAFETY: f64s.
unsafe impl ZeroIsDefault for [f64; 3] {}
// SAFETY: f64, f32 and glam's f32 vectors, defaults 0.
unsafe impl ZeroIsDefault for Aov {}

/// A zeroed vector of `n` values, or `None` when the allocator refuses it. The memory comes
/// zeroed from the allocator (fresh pages, not written): a 1280×720 film with every layer is
/// 110 MB, whose writing took 0.1–0.4 s on a loaded machine before the first sample, and a
/// render cancelled at once (the viewer's) never touches most of it.
fn zeroed<T: ZeroIsDefault>(n: usize) -> Option<Vec<T>> {
    if n == 0 || size_of::<T>() == 0 {
        return Some(Vec::new());
    }
    let layout = std::alloc::Layout::array::<T>(n).ok()?;
    // SAFETY: the layout has a non-zero size (checked above).
    let ptr = unsafe { std::alloc::alloc_zeroed(layout) }.cast::<T>();
    if ptr.is_null() {
        return None;
    }
    // SAFETY: allocated by the global allocator with `T`'s alignment and room for `n`; all-zero
    // bytes are a valid `T` (ZeroIsDefault), so all `n` are initialised.
    Some(unsafe { Vec::from_raw_parts(ptr, n, n) })
}

impl Film {
    /// A black film keeping `layers`; `None` when the memory cannot be had.
    pub fn new(width: u32, height: u32, layers: FilmLayers) -> Option<Self> {
        let n = width as usize * height as usize;
        let optional = |keep: bool| if keep { n } else { 0 };
        Some(Self {
            width,
            height,
            pixels: zeroed(n)?,
            sum_sq: zeroed(optional(layers.sum_sq))?,
            aovs: zeroed(optional(layers.aovs))?,
        })
    }

    /// The film in runs of `len` pixels (the last may be shorter), each with its optional sums.
    pub fn tiles(&mut self, len: usize) -> Vec<Tile<'_>> {
        let mut sum_sq = self.sum_sq.chunks_mut(len);
        let mut aovs = self.aovs.chunks_mut(len);
        self.pixels
            .chunks_mut(len)
            .enumerate()
            .map(|(i, pixels)| Tile {
                first: i * len,
                pixels,
                sum_sq: sum_sq.next().unwrap_or_default(),
                aovs: aovs.next().unwrap_or_default(),
            })
            .collect()
    }

    /// Unbiased variance of one sample of pixel `i`, per channel (zero when squares are not
    /// kept).
    pub fn sample_variance(&self, i: usize) -> [f64; 3] {
        self.sum_sq
            .get(i)
            .map_or([0.0; 3], |q| self.pixels[i].sample_variance(q))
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

    /// The colour image (alpha: the share of samples that hit, a miss counting as
    /// `alpha_miss`) and, when the film kept them, the AOV layers: direct, indirect (never
    /// negative: colour − direct loses a few ulps), albedo, normal and position in world space,
    /// `normal_eye` and `position_eye` through `view` (world → eye), depth, variance (of one
    /// sample, [`crate::image::SAMPLE_VARIANCE_LAYER`], as the statistical test reads it) and sample
    /// count ([`crate::image::SAMPLE_COUNT_LAYER`]). Each sum is
    /// freed once converted, so the film and its output do not both stay whole in memory.
    /// Every value is finite: f64 results beyond `f32::MAX` are held at it.
    pub fn into_rendered(self, alpha_miss: f32, view: DMat4) -> Rendered {
        let Film {
            width,
            height,
            pixels,
            sum_sq,
            aovs,
        } = self;
        let n = pixels.len();
        let mut layers = Vec::new();
        if !aovs.is_empty() {
            let mut direct = layer("direct", &["R", "G", "B"], n);
            let mut indirect = layer("indirect", &["R", "G", "B"], n);
            let mut albedo = layer("albedo", &["R", "G", "B"], n);
            let mut normal = layer("normal", &["X", "Y", "Z"], n);
            let mut normal_eye = layer("normal_eye", &["X", "Y", "Z"], n);
            let mut position = layer("position", &["X", "Y", "Z"], n);
            let mut position_eye = layer("position_eye", &["X", "Y", "Z"], n);
            let mut depth = layer("depth", &["Z"], n);
            // Normals go from world to eye by the inverse transpose of the view.
            let normal_view = view.inverse().transpose();
            for (p, a) in pixels.iter().zip(&aovs) {
                let k = 1.0 / p.count.max(1) as f64;
                for c in 0..3 {
                    let d = a.direct[c] * k;
                    direct.data.push(to_f32(d));
                    indirect.data.push(to_f32((p.sum[c] * k - d).max(0.0)));
                }
                let kf = k as f32;
                albedo.data.extend_from_slice(&(a.albedo * kf).to_array());
                let n_world = a.normal.normalize_or_zero();
                normal.data.extend_from_slice(&n_world.to_array());
                let n_eye = normal_view.transform_vector3(n_world.as_dvec3());
                normal_eye
                    .data
                    .extend_from_slice(&n_eye.normalize_or_zero().as_vec3().to_array());
                // A pixel no sample hit has no position: 0, as in the local renderer.
                let hits = if p.hits > 0 { 1.0 / p.hits as f64 } else { 0.0 };
                let p_world = a.position.as_dvec3() * hits;
                position.data.extend(p_world.to_array().map(to_f32));
                let p_eye = if p.hits > 0 {
                    view.transform_point3(p_world)
                } else {
                    DVec3::ZERO
                };
                position_eye.data.extend(p_eye.to_array().map(to_f32));
                depth.data.push(a.depth * kf);
            }
            drop(aovs);
            layers.extend([
                direct,
                indirect,
                albedo,
                normal,
                normal_eye,
                position,
                position_eye,
                depth,
            ]);
            let mut variance = Vec::with_capacity(3 * n);
            for (p, q) in pixels.iter().zip(&sum_sq) {
                variance.extend(p.sample_variance(q).iter().map(|&v| to_f32(v)));
            }
            drop(sum_sq);
            if variance.len() == 3 * n {
                layers.push(crate::testing::sample_variance_layer(variance));
            }
            let count = pixels.iter().map(|p| p.count as f32).collect();
            layers.push(crate::testing::sample_count_layer(count));
        }
        let mut color = Image::new(width, height, Vec4::ZERO);
        for (c, p) in color.pixels.iter_mut().zip(&pixels) {
            let m = p.mean().map(to_f32);
            let alpha = if p.count == 0 {
                0.0
            } else {
                let misses = (p.count - p.hits) as f64 * alpha_miss as f64;
                ((p.hits as f64 + misses) / p.count as f64) as f32
            };
            *c = Vec4::new(m[0], m[1], m[2], alpha);
        }
        Rendered { color, layers }
    }
}

fn layer(name: &str, channels: &[&str], pixels: usize) -> Layer {
    Layer {
        name: name.to_string(),
        channels: channels.iter().map(|c| c.to_string()).collect(),
        data: Vec::with_capacity(channels.len() * pixels),
    }
}

/// `v` as f32, held at ±`f32::MAX` where it is beyond (a mean of finite f32 samples never is,
/// but a variance of samples near `f32::MAX` is).
fn to_f32(v: f64) -> f32 {
    (v as f32).clamp(-f32::MAX, f32::MAX)
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALL: FilmLayers = FilmLayers {
        sum_sq: true,
        aovs: true,
    };

    fn sample(r: Vec3) -> PathSample {
        PathSample {
            radiance: r,
            direct: r,
            hit: true,
            ..PathSample::default()
        }
    }

    /// The `variance` layer holds the unbiased variance of one sample (what
    /// `crate::image::SAMPLE_VARIANCE_LAYER` means), not the variance of the pixel's mean.
    #[test]
    fn variance_layer_is_per_sample() {
        let mut film = Film::new(1, 1, ALL).unwrap();
        for r in [1.0f32, 2.0, 4.0, 5.0] {
            film.tiles(1)[0].add(0, &sample(Vec3::new(r, 2.0 * r, 0.0)));
        }
        assert!(
            (film.pixels[0].lum_variance_of_mean()
                - 10.0 / 3.0 / 4.0 * (0.2126f64 + 2.0 * 0.7152).powi(2))
            .abs()
                < 1e-4
        );
        let out = film.into_rendered(0.0, DMat4::IDENTITY);
        let layer = |name: &str| &out.layers.iter().find(|l| l.name == name).unwrap().data;
        // Samples 1, 2, 4, 5: mean 3, unbiased variance 10 / 3.
        let v = layer(crate::image::SAMPLE_VARIANCE_LAYER);
        assert!((v[0] - 10.0 / 3.0).abs() < 1e-5, "{v:?}");
        assert!((v[1] - 40.0 / 3.0).abs() < 1e-4, "{v:?}");
        assert_eq!(v[2], 0.0);
        assert_eq!(layer(crate::image::SAMPLE_COUNT_LAYER), &vec![4.0]);
    }

    /// Samples near `f32::MAX` give the largest finite values, not infinity, in the colour,
    /// direct, indirect and variance layers (the f32 sums of before overflowed).
    #[test]
    fn huge_samples_give_finite_layers() {
        let mut film = Film::new(2, 1, ALL).unwrap();
        let huge = Vec3::new(3e38, 1e30, 0.0);
        for k in 0..8 {
            let mut s = sample(if k % 2 == 0 { huge } else { Vec3::ZERO });
            if k % 2 == 0 {
                s.direct = Vec3::ZERO; // all of it indirect
            }
            film.tiles(2)[0].add(0, &s);
            film.tiles(2)[0].add(1, &sample(huge));
        }
        let out = film.into_rendered(0.0, DMat4::IDENTITY);
        for l in &out.layers {
            assert!(
                l.data.iter().all(|v| v.is_finite()),
                "{}: {:?}",
                l.name,
                l.data
            );
        }
        let get = |name: &str| &out.layers.iter().find(|l| l.name == name).unwrap().data;
        assert_eq!(get("direct")[3], 3e38); // pixel 1: 8 × 3e38 summed in f64, mean 3e38
        assert_eq!(get("indirect")[0], 1.5e38);
        assert_eq!(get("variance")[0], f32::MAX); // (3e38)² / 4 · 8/7 is beyond f32
        assert_eq!(out.color.pixels[1].x, 3e38);
    }

    /// Without layers the film keeps 40 bytes a pixel and writes colour and alpha only; the
    /// alpha counts the misses at the background's alpha.
    #[test]
    fn colour_only_film_is_small_and_exact() {
        let colour_only = FilmLayers {
            sum_sq: false,
            aovs: false,
        };
        assert_eq!(colour_only.film_bytes(), 40);
        assert_eq!(ALL.film_bytes(), 128);
        let mut film = Film::new(1, 1, colour_only).unwrap();
        assert!(film.sum_sq.is_empty() && film.aovs.is_empty());
        for hit in [true, false, false, true] {
            let mut s = sample(Vec3::ONE);
            s.hit = hit;
            film.tiles(4)[0].add(0, &s);
        }
        let out = film.into_rendered(0.25, DMat4::IDENTITY);
        assert!(out.layers.is_empty());
        assert_eq!(out.color.pixels[0], Vec4::new(1.0, 1.0, 1.0, 0.625));
    }

    /// Minor page faults of the calling thread so far.
    fn page_faults() -> i64 {
        let mut usage = std::mem::MaybeUninit::<libc::rusage>::zeroed();
        // SAFETY: getrusage fills the struct it is given.
        let usage = unsafe {
            assert_eq!(libc::getrusage(libc::RUSAGE_THREAD, usage.as_mut_ptr()), 0);
            usage.assume_init()
        };
        usage.ru_minflt
    }

    /// A film comes zeroed from the allocator without being written: making a 192 MB one (the
    /// viewer's full-resolution stage, cancelled before it traces) touches almost none of its
    /// 47 000 pages; and it reads as the default film. (Each of its vectors is over glibc's
    /// largest mmap threshold, 32 MB, so they are fresh pages whatever other tests freed.)
    #[test]
    fn a_new_film_is_zero_and_not_written() {
        let before = page_faults();
        let film = Film::new(1500, 1000, ALL).unwrap();
        let faults = page_faults() - before;
        assert!(faults < 1000, "{faults} page faults making a 192 MB film");
        drop(film);
        let film = Film::new(7, 5, ALL).unwrap();
        assert!(
            film.pixels
                .iter()
                .all(|p| p.sum == [0.0; 3] && p.lum_sq == 0.0 && p.count == 0 && p.hits == 0)
        );
        assert!(film.sum_sq.iter().all(|q| *q == [0.0; 3]));
        assert!(film.aovs.iter().all(|a| a.direct == [0.0; 3]
            && a.albedo == Vec3::ZERO
            && a.normal == Vec3::ZERO
            && a.position == Vec3::ZERO
            && a.depth == 0.0));
        assert_eq!((film.pixels.len(), film.aovs.len()), (35, 35));
    }
}
