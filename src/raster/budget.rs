//! What a render target needs, checked against the device's limits before anything is
//! allocated: an image side beyond `maxImageDimension2D` (invalid usage in Vulkan, not an error
//! code), or attachments larger than the device's largest device-local heap, become errors that
//! name both numbers instead of a failed or undefined allocation.

use ash::vk;

use super::context::Context;
use super::error::RasterError;
use super::format::ColorFormat;
use super::target::AOV_PIXEL_BYTES;

/// Bytes per D32 depth sample.
const DEPTH_SAMPLE_BYTES: u64 = 4;

/// The limits of a device that bound a render target.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct DeviceLimits {
    pub device: String,
    /// `maxImageDimension2D`.
    pub max_side: u32,
    /// The largest heap with `DEVICE_LOCAL` memory, in bytes (0 when the device lists none).
    pub heap: u64,
}

impl DeviceLimits {
    pub fn query(ctx: &Context) -> Self {
        // SAFETY: queries on a live physical device.
        let props = unsafe { ctx.instance.get_physical_device_properties(ctx.physical) };
        let memory = unsafe {
            ctx.instance
                .get_physical_device_memory_properties(ctx.physical)
        };
        let heap = memory
            .memory_heaps_as_slice()
            .iter()
            .filter(|h| h.flags.contains(vk::MemoryHeapFlags::DEVICE_LOCAL))
            .map(|h| h.size)
            .max()
            .unwrap_or(0);
        Self {
            device: ctx.info.name.clone(),
            max_side: props.limits.max_image_dimension2_d,
            heap,
        }
    }
}

/// The attachments of one target: its size, samples, AOVs and colour format (resolved).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct TargetShape {
    pub width: u32,
    pub height: u32,
    pub msaa: u32,
    pub aov: bool,
    pub color: ColorFormat,
}

impl TargetShape {
    /// Bytes of the device-local images: the single-sample colour (and AOV) images that are
    /// read back, the multisampled colour when MSAA is on, and depth at every sample.
    pub fn image_bytes(&self) -> u64 {
        let pixels = u64::from(self.width) * u64::from(self.height);
        let samples = u64::from(self.msaa);
        let color = self.color.bytes() as u64;
        let readable = pixels * (color + if self.aov { 2 * AOV_PIXEL_BYTES } else { 0 });
        let multisampled = if self.msaa > 1 {
            pixels * samples * color
        } else {
            0
        };
        readable + multisampled + pixels * samples * DEPTH_SAMPLE_BYTES
    }

    /// Refuses a target the device cannot hold, before any of it is created.
    pub fn check(&self, limits: &DeviceLimits) -> Result<(), RasterError> {
        if self.width > limits.max_side || self.height > limits.max_side {
            return Err(RasterError::ImageTooLarge {
                width: self.width,
                height: self.height,
                max: limits.max_side,
                device: limits.device.clone(),
            });
        }
        let needed = self.image_bytes();
        if limits.heap > 0 && needed > limits.heap {
            return Err(RasterError::OutOfMemory {
                what: format!(
                    "the {}x{} render target ({:?}, MSAA {}x{})",
                    self.width,
                    self.height,
                    self.color,
                    self.msaa,
                    if self.aov { ", AOVs" } else { "" }
                ),
                requested: needed,
                available: Some(limits.heap),
                device: limits.device.clone(),
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shape(side: u32, msaa: u32, aov: bool, color: ColorFormat) -> TargetShape {
        TargetShape {
            width: side,
            height: side,
            msaa,
            aov,
            color,
        }
    }

    #[test]
    fn image_bytes_add_up_every_attachment() {
        let px = 8192u64 * 8192;
        // RGBA32F resolve image + 4 samples of RGBA32F + 4 samples of D32.
        let s = shape(8192, 4, false, ColorFormat::Rgba32F);
        assert_eq!(s.image_bytes(), px * 16 + px * 4 * 16 + px * 4 * 4);
        assert_eq!(s.image_bytes(), 6 << 30);
        // No MSAA: colour and depth only; AOVs add two RGBA32F images.
        let s = shape(100, 1, true, ColorFormat::Rgba16);
        assert_eq!(s.image_bytes(), 100 * 100 * (8 + 32 + 4));
    }

    #[test]
    fn a_target_over_the_limits_names_both_numbers() {
        let limits = DeviceLimits {
            device: "test GPU".into(),
            max_side: 16384,
            heap: 4 << 30,
        };
        let big = shape(8192, 4, false, ColorFormat::Rgba32F);
        let text = big.check(&limits).unwrap_err().to_string();
        assert!(text.contains("6.00 GiB (6442450944 bytes)"), "{text}");
        assert!(text.contains("4.00 GiB (4294967296 bytes)"), "{text}");
        assert!(
            text.contains("8192x8192") && text.contains("test GPU"),
            "{text}"
        );
        // A heap of exactly that size is enough.
        let fits = DeviceLimits {
            heap: big.image_bytes(),
            ..limits.clone()
        };
        assert!(big.check(&fits).is_ok());
        let wide = TargetShape {
            width: 16385,
            height: 1,
            ..shape(1, 1, false, ColorFormat::Rgba8)
        };
        let text = wide.check(&limits).unwrap_err().to_string();
        assert!(text.contains("16385x1") && text.contains("16384"), "{text}");
    }
}
