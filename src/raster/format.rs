//! The colour attachment's format. The default, [`ColorFormat::Auto`], is RGBA32F for HDR
//! output (values above 1 survive into EXR) and 16-bit UNORM when clamping: that holds exactly
//! what a 16-bit PNG stores and is much cheaper on lavapipe, whose float render targets cost
//! about 13 ms more per 1920x1080 frame (clear, store, copy of 33 MB instead of 17 MB). 8-bit
//! UNORM holds what an 8-bit PNG stores (and OpenGL's RGBA8 buffers). The AOV attachments'
//! format is fixed.

use ash::vk;

/// AOV attachments (positions, normals) are always 32-bit floats.
pub const AOV_FORMAT: vk::Format = vk::Format::R32G32B32A32_SFLOAT;
/// Bytes per AOV pixel.
pub const AOV_PIXEL_BYTES: u64 = 16;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum ColorFormat {
    /// [`ColorFormat::Rgba16`] when clamping, [`ColorFormat::Rgba32F`] for HDR.
    #[default]
    Auto,
    /// `R32G32B32A32_SFLOAT`: linear HDR (or clamped) floats.
    Rgba32F,
    /// `R16G16B16A16_UNORM`: [0, 1] in steps of 1/65535; needs clamping.
    Rgba16,
    /// `R8G8B8A8_UNORM`: [0, 1] in steps of 1/255; needs clamping.
    Rgba8,
}

impl ColorFormat {
    /// The concrete format for output that is clamped (`clamp`) or HDR; `Auto` resolves, the
    /// others stay.
    pub fn resolve(self, clamp: bool) -> ColorFormat {
        match self {
            ColorFormat::Auto if clamp => ColorFormat::Rgba16,
            ColorFormat::Auto => ColorFormat::Rgba32F,
            other => other,
        }
    }

    /// The Vulkan format (`Auto` as its HDR choice; the renderer resolves it first).
    pub(crate) fn vk(self) -> vk::Format {
        match self {
            ColorFormat::Auto | ColorFormat::Rgba32F => vk::Format::R32G32B32A32_SFLOAT,
            ColorFormat::Rgba16 => vk::Format::R16G16B16A16_UNORM,
            ColorFormat::Rgba8 => vk::Format::R8G8B8A8_UNORM,
        }
    }

    /// Bytes per pixel.
    pub(crate) fn bytes(self) -> usize {
        match self {
            ColorFormat::Auto | ColorFormat::Rgba32F => 16,
            ColorFormat::Rgba16 => 8,
            ColorFormat::Rgba8 => 4,
        }
    }

    /// True when the format can hold values outside [0, 1] (`Auto` can: it picks RGBA32F for
    /// HDR output).
    pub fn is_hdr(self) -> bool {
        matches!(self, ColorFormat::Auto | ColorFormat::Rgba32F)
    }

    /// Decodes one pixel's bytes (native byte order, as the device wrote them).
    #[inline]
    pub(crate) fn decode(self, p: &[u8]) -> glam::Vec4 {
        match self {
            ColorFormat::Auto | ColorFormat::Rgba32F => {
                let f = |i: usize| f32::from_ne_bytes([p[i], p[i + 1], p[i + 2], p[i + 3]]);
                glam::Vec4::new(f(0), f(4), f(8), f(12))
            }
            ColorFormat::Rgba16 => {
                let f = |i: usize| u16::from_ne_bytes([p[i], p[i + 1]]) as f32 / 65535.0;
                glam::Vec4::new(f(0), f(2), f(4), f(6))
            }
            ColorFormat::Rgba8 => {
                let f = |i: usize| p[i] as f32 / 255.0;
                glam::Vec4::new(f(0), f(1), f(2), f(3))
            }
        }
    }
}

impl std::str::FromStr for ColorFormat {
    type Err = String;

    /// `auto`, `rgba32f`, `rgba16` or `rgba8` (for a `--color-format` flag).
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "auto" => Ok(ColorFormat::Auto),
            "rgba32f" => Ok(ColorFormat::Rgba32F),
            "rgba16" => Ok(ColorFormat::Rgba16),
            "rgba8" => Ok(ColorFormat::Rgba8),
            other => Err(format!(
                "unknown colour format `{other}`: use auto, rgba32f, rgba16 or rgba8"
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decodes_each_format() {
        let f: Vec<u8> = [0.5f32, 2.0, -1.0, 1.0]
            .iter()
            .flat_map(|x| x.to_ne_bytes())
            .collect();
        assert_eq!(
            ColorFormat::Rgba32F.decode(&f),
            glam::Vec4::new(0.5, 2.0, -1.0, 1.0)
        );
        let h: Vec<u8> = [0u16, 65535, 32768, 65535]
            .iter()
            .flat_map(|x| x.to_ne_bytes())
            .collect();
        assert_eq!(
            ColorFormat::Rgba16.decode(&h),
            glam::Vec4::new(0.0, 1.0, 32768.0 / 65535.0, 1.0)
        );
        assert_eq!(
            ColorFormat::Rgba8.decode(&[0, 255, 51, 255]),
            glam::Vec4::new(0.0, 1.0, 0.2, 1.0)
        );
        assert_eq!("RGBA8".parse::<ColorFormat>(), Ok(ColorFormat::Rgba8));
        assert!("rgb565".parse::<ColorFormat>().is_err());
    }

    #[test]
    fn auto_is_16_bit_when_clamping_and_float_for_hdr() {
        assert_eq!("auto".parse::<ColorFormat>(), Ok(ColorFormat::Auto));
        assert_eq!(ColorFormat::default(), ColorFormat::Auto);
        assert_eq!(ColorFormat::Auto.resolve(true), ColorFormat::Rgba16);
        assert_eq!(ColorFormat::Auto.resolve(false), ColorFormat::Rgba32F);
        assert_eq!(ColorFormat::Rgba8.resolve(false), ColorFormat::Rgba8);
        assert_eq!(ColorFormat::Rgba32F.resolve(true), ColorFormat::Rgba32F);
        assert!(ColorFormat::Auto.is_hdr());
    }
}
