//! A signed difference picture: where the test image is brighter (red) or darker (blue) than the
//! reference, by luminance.

use glam::Vec4;

use super::{Image, LUMINANCE_WEIGHTS, MetricError, check_pair};

/// `d = Y(test) − Y(reference)` per pixel (Rec. 709 luminance of linear RGB), shown as red `d / s`
/// where positive and blue `−d / s` where negative, black where equal; `s` is `scale` or, when
/// `None`, the largest `|d|` (so the strongest difference is full red or blue). Returns the
/// picture (display values: write it with the default PNG options) and the `s` used, which a
/// colour bar or caption should show.
pub fn signed_difference(
    test: &Image,
    reference: &Image,
    scale: Option<f64>,
) -> Result<(Image, f64), MetricError> {
    check_pair(test, reference)?;
    let y = |p: &Vec4| -> f64 { (0..3).map(|c| p[c] as f64 * LUMINANCE_WEIGHTS[c]).sum() };
    let d: Vec<f64> = test
        .pixels
        .iter()
        .zip(&reference.pixels)
        .map(|(a, b)| y(a) - y(b))
        .collect();
    let s = scale.unwrap_or_else(|| d.iter().fold(0.0f64, |m, v| m.max(v.abs())));
    let pixels = d
        .iter()
        .map(|&v| {
            let t = if s > 0.0 {
                (v / s).clamp(-1.0, 1.0)
            } else {
                0.0
            } as f32;
            Vec4::new(t.max(0.0), 0.0, (-t).max(0.0), 1.0)
        })
        .collect();
    Ok((
        Image {
            width: test.width,
            height: test.height,
            pixels,
        },
        s,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brighter_is_red_darker_is_blue() {
        let reference = Image::new(3, 1, Vec4::splat(0.5));
        let mut test = reference.clone();
        test.pixels[0] = Vec4::splat(0.75); // +0.25
        test.pixels[2] = Vec4::splat(0.375); // −0.125
        let (pic, s) = signed_difference(&test, &reference, None).unwrap();
        assert!((s - 0.25).abs() < 1e-9);
        assert_eq!(pic.pixels[0], Vec4::new(1.0, 0.0, 0.0, 1.0));
        assert_eq!(pic.pixels[1], Vec4::new(0.0, 0.0, 0.0, 1.0));
        assert_eq!(pic.pixels[2], Vec4::new(0.0, 0.0, 0.5, 1.0));
        // A fixed scale clamps larger differences.
        let (pic, s) = signed_difference(&test, &reference, Some(0.1)).unwrap();
        assert_eq!(s, 0.1);
        assert_eq!(pic.pixels[2], Vec4::new(0.0, 0.0, 1.0, 1.0));
        // Identical images: all black, scale 0.
        let (pic, s) = signed_difference(&reference, &reference, None).unwrap();
        assert_eq!(s, 0.0);
        assert!(pic.pixels.iter().all(|p| p.truncate() == glam::Vec3::ZERO));
        assert!(signed_difference(&Image::new(2, 2, Vec4::ONE), &reference, None).is_err());
    }
}
