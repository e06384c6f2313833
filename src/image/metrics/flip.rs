//! FLIP (Andersson et al. 2020, "FLIP: A Difference Evaluator for Alternating Images", HPG),
//! through NVIDIA's reference implementation in the `nv-flip` crate.
//!
//! LDR-FLIP compares what a display shows: both images go through a [`DisplayTransform`] to
//! 8-bit code values, which FLIP reads as sRGB. With the default (linear, clamp: the PNG default)
//! that is exactly the bytes of the PNGs illum writes, as a viewer would show them. NaN becomes 0
//! there (use RMSE to catch NaN). The per-pixel error lies in [0, 1]; percentiles are nearest-rank
//! over all pixels (unweighted, unlike FLIP's own weighted histogram).

use glam::Vec4;

use super::{Image, MetricError, check_pair};
use crate::image::DisplayTransform;

/// How FLIP sees the images.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlipOptions {
    /// Linear values to display values; the default matches the PNG writer's default.
    pub display: DisplayTransform,
    /// Pixels per degree of visual angle; FLIP's default 67 is a 0.7 m distance from a 24-inch
    /// 4K monitor.
    pub pixels_per_degree: f32,
}

impl Default for FlipOptions {
    fn default() -> Self {
        Self {
            display: DisplayTransform::default(),
            pixels_per_degree: nv_flip::DEFAULT_PIXELS_PER_DEGREE,
        }
    }
}

/// FLIP's error statistics and its per-pixel error map.
#[derive(Debug, Clone, PartialEq)]
pub struct Flip {
    pub mean: f64,
    pub p50: f64,
    pub p90: f64,
    pub p99: f64,
    pub max: f64,
    /// Per-pixel error as grey (R = G = B = error, A = 1); see [`flip_heatmap`] for colour.
    pub map: Image,
}

/// FLIP error of `test` against `reference`.
pub fn flip(test: &Image, reference: &Image, options: &FlipOptions) -> Result<Flip, MetricError> {
    check_pair(test, reference)?;
    let (w, h) = (test.width, test.height);
    let to_flip = |img: &Image| {
        let bytes: Vec<u8> = img
            .pixels
            .iter()
            .flat_map(|p| {
                let d = options.display.apply(p.truncate());
                [d.x, d.y, d.z].map(|v| (v * 255.0).round() as u8)
            })
            .collect();
        nv_flip::FlipImageRgb8::with_data(w, h, &bytes)
    };
    let errors =
        nv_flip::flip(to_flip(reference), to_flip(test), options.pixels_per_degree).to_vec();
    let mut sorted = errors.clone();
    sorted.sort_by(f32::total_cmp);
    let rank = |p: f64| {
        let i = ((p * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len()) - 1;
        sorted[i] as f64
    };
    let mean = errors.iter().map(|&e| e as f64).sum::<f64>() / errors.len() as f64;
    Ok(Flip {
        mean,
        p50: rank(0.50),
        p90: rank(0.90),
        p99: rank(0.99),
        max: *sorted.last().unwrap_or(&0.0) as f64,
        map: Image {
            width: w,
            height: h,
            pixels: errors.iter().map(|&e| Vec4::new(e, e, e, 1.0)).collect(),
        },
    })
}

/// Colours a FLIP error map with FLIP's magma colour map. The result holds display values:
/// written as a PNG with the default (linear) options it gives FLIP's own heat-map colours.
pub fn flip_heatmap(map: &Image) -> Image {
    let lut = nv_flip::magma_lut().to_vec();
    let pixels = map
        .pixels
        .iter()
        .map(|p| {
            let i = (p.x.clamp(0.0, 1.0) * 255.0).round() as usize;
            let c = &lut[i * 3..i * 3 + 3];
            Vec4::new(c[0] as f32, c[1] as f32, c[2] as f32, 255.0) / 255.0
        })
        .collect();
    Image {
        width: map.width,
        height: map.height,
        pixels,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn checker(v: f32) -> Image {
        let mut img = Image::new(24, 24, Vec4::ONE);
        for y in 0..24 {
            for x in 0..24 {
                let on = ((x / 4) + (y / 4)) % 2 == 0;
                img.set(
                    x,
                    y,
                    if on {
                        Vec4::new(v, v * 0.5, 0.1, 1.0)
                    } else {
                        Vec4::ONE * 0.2
                    },
                );
            }
        }
        img
    }

    #[test]
    fn identical_images_have_zero_error() {
        let a = checker(0.8);
        let f = flip(&a, &a, &FlipOptions::default()).unwrap();
        assert_eq!((f.mean, f.p99, f.max), (0.0, 0.0, 0.0));
    }

    #[test]
    fn black_against_white_is_near_one() {
        let black = Image::new(32, 32, Vec4::new(0.0, 0.0, 0.0, 1.0));
        let white = Image::new(32, 32, Vec4::ONE);
        let f = flip(&black, &white, &FlipOptions::default()).unwrap();
        assert!(f.mean > 0.9 && f.mean <= 1.0, "{}", f.mean);
        assert!(f.p50 > 0.9);
    }

    #[test]
    fn percentiles_are_ordered_and_map_localises_the_change() {
        let reference = checker(0.8);
        let mut test = reference.clone();
        for y in 0..6 {
            for x in 0..6 {
                test.set(x, y, Vec4::new(0.0, 1.0, 0.0, 1.0));
            }
        }
        let f = flip(&test, &reference, &FlipOptions::default()).unwrap();
        assert!(f.mean > 0.0);
        assert!(f.p50 <= f.p90 && f.p90 <= f.p99 && f.p99 <= f.max);
        // 36 of 576 pixels changed (6.25 %): the median is untouched, the 99th percentile is not.
        assert!(f.p50 < 0.05, "{}", f.p50);
        assert!(f.p99 > 0.3, "{}", f.p99);
        assert!(f.map.get(2, 2).x > f.map.get(20, 20).x);
    }

    #[test]
    fn display_transform_matters() {
        // Values above 1 clamp to the same display value unless exposure brings them down.
        let a = Image::new(16, 16, Vec4::new(2.0, 2.0, 2.0, 1.0));
        let b = Image::new(16, 16, Vec4::new(4.0, 4.0, 4.0, 1.0));
        assert_eq!(flip(&a, &b, &FlipOptions::default()).unwrap().mean, 0.0);
        let dark = FlipOptions {
            display: DisplayTransform {
                exposure: -2.0,
                ..DisplayTransform::default()
            },
            ..FlipOptions::default()
        };
        assert!(flip(&a, &b, &dark).unwrap().mean > 0.1);
    }

    #[test]
    fn heatmap_uses_magma_ends() {
        let map = Image {
            width: 2,
            height: 1,
            pixels: vec![Vec4::ZERO, Vec4::ONE],
        };
        let heat = flip_heatmap(&map);
        // Magma runs from near-black to pale yellow.
        assert!(heat.pixels[0].truncate().max_element() < 0.05);
        assert!(heat.pixels[1].x > 0.9 && heat.pixels[1].y > 0.9);
    }
}
