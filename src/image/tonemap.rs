//! Display transforms: exposure, tone mapping and transfer encoding, applied only when a linear
//! image becomes 8- or 16-bit display values (PNG, FLIP).
//!
//! The order is fixed: `v · 2^exposure`, then the tone map per channel (result in [0, 1]), then
//! the encoding. The default, [`DisplayTransform::default`] = exposure 0, [`Tonemap::Clamp`],
//! [`Encoding::Linear`], is what classic OpenGL did (values straight into the framebuffer, no
//! gamma) and is what both renderers use so their PNGs compare byte for byte.

use std::fmt;
use std::str::FromStr;

use glam::Vec3;

/// How linear values above 1 are brought into [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Tonemap {
    /// `clamp(x, 0, 1)`: what an OpenGL fixed-point framebuffer does.
    #[default]
    Clamp,
    /// Reinhard et al. 2002, simple global operator `x / (1 + x)` per channel.
    Reinhard,
    /// Narkowicz 2015, "ACES Filmic Tone Mapping Curve", the fitted rational curve
    /// `x(2.51x + 0.03) / (x(2.43x + 0.59) + 0.14)`, clamped to [0, 1]. No 0.6 pre-scale is
    /// applied: use the exposure for that (−0.737 stops).
    /// <https://knarkowicz.wordpress.com/2016/01/06/aces-filmic-tone-mapping-curve/>
    Aces,
}

/// The transfer function from linear [0, 1] values to stored code values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Encoding {
    /// Stored as is (classic OpenGL, and the OpenGL references in `tests/data/gl/`).
    #[default]
    Linear,
    /// The sRGB OETF (IEC 61966-2-1), piecewise: `12.92 x` up to 0.0031308, else
    /// `1.055 x^(1/2.4) − 0.055`.
    Srgb,
}

/// Exposure, tone map and encoding together: linear radiance to display values in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DisplayTransform {
    /// In stops: values are multiplied by `2^exposure` before tone mapping.
    pub exposure: f32,
    pub tonemap: Tonemap,
    pub encoding: Encoding,
}

impl DisplayTransform {
    /// Linear colour to display values in [0, 1]. NaN maps to 0 (callers that must reject NaN
    /// check before, as the PNG writer does).
    pub fn apply(&self, linear: Vec3) -> Vec3 {
        let scale = self.exposure.exp2();
        let f = |x: f32| {
            let x = x * scale;
            let t = match self.tonemap {
                Tonemap::Clamp => x,
                Tonemap::Reinhard => reinhard(x.max(0.0)),
                Tonemap::Aces => aces_narkowicz(x.max(0.0)),
            };
            let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
            self.encoding.encode(t)
        };
        Vec3::new(f(linear.x), f(linear.y), f(linear.z))
    }
}

impl Encoding {
    /// Linear [0, 1] to stored value.
    pub fn encode(self, linear: f32) -> f32 {
        match self {
            Encoding::Linear => linear,
            Encoding::Srgb => srgb_oetf(linear),
        }
    }

    /// Stored value to linear: the inverse of [`Encoding::encode`].
    pub fn decode(self, stored: f32) -> f32 {
        match self {
            Encoding::Linear => stored,
            Encoding::Srgb => srgb_eotf(stored),
        }
    }
}

/// `x / (1 + x)`.
pub fn reinhard(x: f32) -> f32 {
    x / (1.0 + x)
}

/// Narkowicz's fitted ACES curve, clamped to [0, 1].
pub fn aces_narkowicz(x: f32) -> f32 {
    let (a, b, c, d, e) = (2.51, 0.03, 2.43, 0.59, 0.14);
    ((x * (a * x + b)) / (x * (c * x + d) + e)).clamp(0.0, 1.0)
}

/// The sRGB encoding (linear to non-linear), exact piecewise form.
pub fn srgb_oetf(x: f32) -> f32 {
    if x <= 0.0031308 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

/// The sRGB decoding (non-linear to linear), exact piecewise form; threshold 0.04045.
pub fn srgb_eotf(v: f32) -> f32 {
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

impl FromStr for Tonemap {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "clamp" => Ok(Tonemap::Clamp),
            "reinhard" => Ok(Tonemap::Reinhard),
            "aces" => Ok(Tonemap::Aces),
            _ => Err(format!(
                "unknown tone map `{s}` (expected clamp, reinhard or aces)"
            )),
        }
    }
}

impl FromStr for Encoding {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "linear" => Ok(Encoding::Linear),
            "srgb" => Ok(Encoding::Srgb),
            _ => Err(format!("unknown encoding `{s}` (expected linear or srgb)")),
        }
    }
}

impl fmt::Display for Tonemap {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Tonemap::Clamp => "clamp",
            Tonemap::Reinhard => "reinhard",
            Tonemap::Aces => "aces",
        })
    }
}

impl fmt::Display for Encoding {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Encoding::Linear => "linear",
            Encoding::Srgb => "srgb",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f32, b: f64, tol: f64) {
        assert!((a as f64 - b).abs() <= tol, "{a} vs {b}");
    }

    #[test]
    fn aces_matches_hand_values() {
        // f(1) = 2.54 / 3.16; f(0.18) = 0.18·0.4818 / (0.18·1.0274 + 0.14).
        close(aces_narkowicz(0.0), 0.0, 1e-7);
        close(aces_narkowicz(1.0), 2.54 / 3.16, 1e-6);
        close(aces_narkowicz(0.18), 0.086724 / 0.324932, 1e-6);
        // The curve's asymptote a/c = 2.51/2.43 exceeds 1, so large values clamp.
        close(aces_narkowicz(1000.0), 1.0, 1e-7);
    }

    #[test]
    fn reinhard_matches_hand_values() {
        close(reinhard(0.0), 0.0, 0.0);
        close(reinhard(1.0), 0.5, 1e-7);
        close(reinhard(3.0), 0.75, 1e-7);
    }

    #[test]
    fn srgb_is_piecewise_at_0_0031308() {
        close(srgb_oetf(0.0031308), 0.0031308 * 12.92, 1e-7);
        // Just above the knee the power branch applies; both branches meet there (continuity).
        let above = 0.0031309f64;
        close(
            srgb_oetf(above as f32),
            1.055 * above.powf(1.0 / 2.4) - 0.055,
            1e-6,
        );
        close(srgb_oetf(0.5), 1.055 * 0.5f64.powf(1.0 / 2.4) - 0.055, 1e-6);
        close(srgb_oetf(1.0), 1.0, 1e-6);
        close(srgb_oetf(0.18), 0.461356, 1e-5);
    }

    #[test]
    fn srgb_decode_inverts_encode() {
        for i in 0..=1000 {
            let x = i as f32 / 1000.0;
            close(srgb_eotf(srgb_oetf(x)), x as f64, 2e-6);
        }
    }

    #[test]
    fn display_applies_exposure_then_tonemap_then_encoding() {
        let d = DisplayTransform {
            exposure: 1.0,
            tonemap: Tonemap::Reinhard,
            encoding: Encoding::Srgb,
        };
        // 0.5 · 2 = 1 -> Reinhard 0.5 -> sRGB(0.5).
        let v = d.apply(Vec3::splat(0.5));
        close(v.x, 1.055 * 0.5f64.powf(1.0 / 2.4) - 0.055, 1e-6);
        let default = DisplayTransform::default().apply(Vec3::new(-0.5, 0.25, 7.0));
        assert_eq!(default, Vec3::new(0.0, 0.25, 1.0));
        assert_eq!(DisplayTransform::default().apply(Vec3::NAN), Vec3::ZERO);
    }

    #[test]
    fn names_parse_and_print() {
        for t in [Tonemap::Clamp, Tonemap::Reinhard, Tonemap::Aces] {
            assert_eq!(t.to_string().parse::<Tonemap>(), Ok(t));
        }
        for e in [Encoding::Linear, Encoding::Srgb] {
            assert_eq!(e.to_string().parse::<Encoding>(), Ok(e));
        }
        assert!(
            "gamma"
                .parse::<Encoding>()
                .unwrap_err()
                .contains("linear or srgb")
        );
    }
}
