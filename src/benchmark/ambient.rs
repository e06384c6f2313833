//! The fitted ambient: the global-ambient colour that brings the local model closest, in least
//! squares, to a global-illumination reference.
//!
//! With clamping off the local image is affine in the global ambient `g` (per channel):
//! `L(g) = L0 + g · a`, where `L0` is the render with `g = 0` and `a` the material-ambient image.
//! The bench measures `a` as `L(1) − L0` ([`ambient_image`]): in theory the same as a render with
//! `g = 1`, every light off and no emission, but on the raster backend that lights-off render
//! differs from `L(1) − L0` by up to 0.15 (default scene, flat shading; reported), while
//! `L0 + g · (L(1) − L0)` matches the render at `g` to 1e-7. Minimising `Σ (L0 + g·a − G)²`
//! over the pixels gives `g = Σ a·(G − L0) / Σ a²`; pixels where no surface is seen have `a = 0`
//! and drop out. A one-variable convex quadratic's minimum over `g ≥ 0` is that value clamped at
//! 0 (OpenGL's ambient cannot be negative in any useful sense).

use glam::Vec3;

use crate::image::Image;
use crate::image::metrics::{MetricError, check_pair};
use crate::scene::Scene;

/// Least-squares global ambient per channel (≥ 0) such that `base + g · ambient` is closest to
/// `reference`. A channel whose ambient image is all zero (nothing reflects ambient) gets 0.
pub fn fit_ambient(ambient: &Image, base: &Image, reference: &Image) -> Result<Vec3, MetricError> {
    check_pair(ambient, reference)?;
    check_pair(base, reference)?;
    let mut num = [0.0f64; 3];
    let mut den = [0.0f64; 3];
    for ((a, l0), g) in ambient
        .pixels
        .iter()
        .zip(&base.pixels)
        .zip(&reference.pixels)
    {
        for c in 0..3 {
            let (a, l0, g) = (a[c] as f64, l0[c] as f64, g[c] as f64);
            num[c] += a * (g - l0);
            den[c] += a * a;
        }
    }
    let fit = |c: usize| {
        if den[c] > 0.0 {
            (num[c] / den[c]).max(0.0) as f32
        } else {
            0.0
        }
    };
    Ok(Vec3::new(fit(0), fit(1), fit(2)))
}

/// The material-ambient image `a = L(1) − L(0)` from renders at global ambient 1 and 0.
pub fn ambient_image(at_one: &Image, at_zero: &Image) -> Result<Image, MetricError> {
    check_pair(at_one, at_zero)?;
    Ok(Image {
        width: at_one.width,
        height: at_one.height,
        pixels: at_one
            .pixels
            .iter()
            .zip(&at_zero.pixels)
            .map(|(one, zero)| (one.truncate() - zero.truncate()).extend(1.0))
            .collect(),
    })
}

/// `scene` with its global ambient replaced.
pub fn with_global_ambient(scene: &Scene, ambient: Vec3) -> Scene {
    let mut s = scene.clone();
    s.light_model.ambient = ambient;
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec4;

    fn image(values: &[[f32; 3]]) -> Image {
        Image {
            width: values.len() as u32,
            height: 1,
            pixels: values
                .iter()
                .map(|v| Vec3::from_array(*v).extend(1.0))
                .collect(),
        }
    }

    #[test]
    fn recovers_an_exact_ambient() {
        let a = image(&[
            [0.2, 0.1, 0.0],
            [0.5, 0.3, 0.4],
            [0.0, 0.0, 0.0],
            [0.9, 0.7, 0.1],
        ]);
        let l0 = image(&[
            [0.1, 0.0, 0.3],
            [0.2, 0.2, 0.2],
            [0.0, 0.0, 0.0],
            [0.05, 0.4, 0.0],
        ]);
        let g = Vec3::new(0.3, 0.7, 1.5);
        let reference = Image {
            pixels: a
                .pixels
                .iter()
                .zip(&l0.pixels)
                .map(|(a, l)| (l.truncate() + g * a.truncate()).extend(1.0))
                .collect(),
            ..a.clone()
        };
        let fit = fit_ambient(&a, &l0, &reference).unwrap();
        assert!((fit - g).abs().max_element() < 1e-6, "{fit}");
    }

    #[test]
    fn minimises_the_squared_error() {
        // Noisy data: the closed form must beat every nearby value (an independent f64 scan).
        let a = image(&[[0.2, 0.4, 0.1], [0.6, 0.1, 0.3], [0.3, 0.9, 0.8]]);
        let l0 = image(&[[0.1, 0.1, 0.1], [0.0, 0.3, 0.2], [0.2, 0.1, 0.0]]);
        let reference = image(&[[0.25, 0.5, 0.3], [0.4, 0.2, 0.6], [0.3, 0.8, 0.9]]);
        let fit = fit_ambient(&a, &l0, &reference).unwrap();
        for c in 0..3 {
            let sse = |g: f64| -> f64 {
                (0..3)
                    .map(|i| {
                        let r = l0.pixels[i][c] as f64 + g * a.pixels[i][c] as f64
                            - reference.pixels[i][c] as f64;
                        r * r
                    })
                    .sum()
            };
            let best = sse(fit[c] as f64);
            for k in -100..=100 {
                let g = fit[c] as f64 + k as f64 * 1e-3;
                assert!(best <= sse(g) + 1e-9, "channel {c}: {g} beats {}", fit[c]);
            }
        }
    }

    #[test]
    fn negative_fit_clamps_and_no_ambient_gives_zero() {
        let a = image(&[[0.5, 0.0, 0.5]]);
        let l0 = image(&[[0.8, 0.8, 0.1]]);
        let reference = image(&[[0.2, 0.3, 0.6]]);
        let fit = fit_ambient(&a, &l0, &reference).unwrap();
        assert_eq!(fit.x, 0.0, "brighter local image: ambient clamps at 0");
        assert_eq!(fit.y, 0.0, "no ambient reflectance: 0");
        assert!((fit.z - 1.0).abs() < 1e-6);
    }

    #[test]
    fn size_mismatch_is_an_error() {
        let small = Image::new(2, 2, Vec4::ONE);
        let big = Image::new(3, 2, Vec4::ONE);
        assert!(fit_ambient(&small, &small, &big).is_err());
    }

    #[test]
    fn ambient_image_is_the_difference() {
        let one = image(&[[0.5, 0.4, 0.3]]);
        let zero = image(&[[0.1, 0.1, 0.1]]);
        let a = ambient_image(&one, &zero).unwrap();
        assert!(
            (a.pixels[0].truncate() - Vec3::new(0.4, 0.3, 0.2))
                .abs()
                .max_element()
                < 1e-6
        );
        assert!(ambient_image(&one, &Image::new(2, 1, Vec4::ONE)).is_err());
    }
}
