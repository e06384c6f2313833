//! Mipmap chains built as Mesa builds them for `glGenerateMipmap` / `GL_GENERATE_MIPMAP`: each
//! level is a 2×2 box filter of the one above (a 1-texel side averages 2 texels), colour
//! textures averaged in linear light (decoded from sRGB, averaged, re-encoded with rounding, as
//! Mesa's blit through an sRGB view does), data textures averaged as stored. Sizes halve with
//! `max(1, side / 2)`. For power-of-two sides this is exactly the box of Mesa's
//! `util_gen_mipmap`; an odd side > 1 drops its last row or column here.

use super::ColorSpace;

/// One mipmap level: RGBA8 texels, row 0 at the top. `{:?}` prints the size, not the texels.
#[derive(Clone, PartialEq)]
pub struct MipLevel {
    pub width: u32,
    pub height: u32,
    pub rgba8: Vec<u8>,
}

impl std::fmt::Debug for MipLevel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MipLevel")
            .field("width", &self.width)
            .field("height", &self.height)
            .finish_non_exhaustive()
    }
}

/// The sRGB transfer function's inverse (IEC 61966-2-1), byte → linear.
pub fn srgb_decode(v: u8) -> f32 {
    let c = v as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear → sRGB byte, rounded to nearest.
pub fn srgb_encode(x: f32) -> u8 {
    let x = x.clamp(0.0, 1.0);
    let c = if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    };
    (c * 255.0).round() as u8
}

/// `base` followed by every smaller level down to 1×1.
pub fn chain(base: MipLevel, space: ColorSpace) -> Vec<MipLevel> {
    let mut levels = vec![base];
    loop {
        let last = levels.last().expect("level 0 is there");
        if last.width == 1 && last.height == 1 {
            return levels;
        }
        let next = halve(last, space);
        levels.push(next);
    }
}

fn halve(src: &MipLevel, space: ColorSpace) -> MipLevel {
    let (w, h) = ((src.width / 2).max(1), (src.height / 2).max(1));
    let decode = |v: u8, channel: usize| match space {
        ColorSpace::Srgb if channel < 3 => srgb_decode(v),
        _ => v as f32 / 255.0,
    };
    let encode = |x: f32, channel: usize| match space {
        ColorSpace::Srgb if channel < 3 => srgb_encode(x),
        _ => (x.clamp(0.0, 1.0) * 255.0).round() as u8,
    };
    let xs = |x: u32| {
        if src.width == 1 {
            [0, 0]
        } else {
            [2 * x, 2 * x + 1]
        }
    };
    let ys = |y: u32| {
        if src.height == 1 {
            [0, 0]
        } else {
            [2 * y, 2 * y + 1]
        }
    };
    let mut rgba8 = Vec::with_capacity((w * h * 4) as usize);
    for y in 0..h {
        for x in 0..w {
            for c in 0..4 {
                let mut sum = 0.0f32;
                for sy in ys(y) {
                    for sx in xs(x) {
                        let i = 4 * (sy as usize * src.width as usize + sx as usize) + c;
                        sum += decode(src.rgba8[i], c);
                    }
                }
                rgba8.push(encode(sum / 4.0, c));
            }
        }
    }
    MipLevel {
        width: w,
        height: h,
        rgba8,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_round_trips_every_byte() {
        for v in 0..=255u8 {
            assert_eq!(srgb_encode(srgb_decode(v)), v);
        }
    }

    #[test]
    fn levels_halve_down_to_one_texel() {
        let base = MipLevel {
            width: 8,
            height: 2,
            rgba8: vec![7; 8 * 2 * 4],
        };
        let sizes: Vec<_> = chain(base, ColorSpace::Linear)
            .iter()
            .map(|l| (l.width, l.height))
            .collect();
        assert_eq!(sizes, [(8, 2), (4, 1), (2, 1), (1, 1)]);
    }

    #[test]
    fn a_black_and_white_checker_averages_in_linear_light() {
        // 2×2 checker: the level-1 texel is half the light of white, which sRGB writes as 188
        // (0.5 linear), not the 128 an average of the stored bytes would give.
        let (b, w) = ([0, 0, 0, 255], [255, 255, 255, 255]);
        let base = MipLevel {
            width: 2,
            height: 2,
            rgba8: [b, w, w, b].concat(),
        };
        let srgb = chain(base.clone(), ColorSpace::Srgb);
        assert_eq!(srgb[1].rgba8, [188, 188, 188, 255]);
        let linear = chain(base, ColorSpace::Linear);
        assert_eq!(linear[1].rgba8, [128, 128, 128, 255]);
    }
}
