//! What a render target needs, checked against the device's limits before anything is
//! allocated: an image side beyond `maxImageDimension2D` (invalid usage in Vulkan, not an error
//! code) and an attachment or readback buffer larger than `maxMemoryAllocationSize` (lavapipe
//! refuses those: 8192² RGBA32F at MSAA 4 is a 4 GiB image) become errors that name both
//! numbers.
//!
//! The sum is not checked against the heap size: lavapipe reports a 2 GiB heap yet renders
//! 3.5 GiB of attachments (8192² RGBA16 at MSAA 4), so a refusal there would be wrong. An
//! allocation that fails anyway says how many bytes it asked for.

use ash::vk;

use super::context::Context;
use super::error::RasterError;
use super::format::{AOV_FORMAT, AOV_PIXEL_BYTES, ColorFormat};

/// Bytes per D32 depth sample.
const DEPTH_SAMPLE_BYTES: u64 = 4;

/// The limits of a device that bound a render target.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct DeviceLimits {
    pub device: String,
    /// `maxImageDimension2D`.
    pub max_side: u32,
    /// `maxMemoryAllocationSize` (Vulkan 1.1), in bytes.
    pub max_allocation: u64,
}

impl DeviceLimits {
    pub fn query(ctx: &Context) -> Self {
        let mut maintenance3 = vk::PhysicalDeviceMaintenance3Properties::default();
        let mut props = vk::PhysicalDeviceProperties2::default().push_next(&mut maintenance3);
        // SAFETY: a query on a live physical device of a Vulkan 1.1 instance.
        unsafe {
            ctx.instance
                .get_physical_device_properties2(ctx.physical, &mut props)
        };
        let max_side = props.properties.limits.max_image_dimension2_d;
        Self {
            device: ctx.info.name.clone(),
            max_side,
            max_allocation: maintenance3.max_memory_allocation_size,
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
    /// Each allocation the target makes, named, with its size in bytes (before the driver's
    /// alignment): the single-sample colour (and AOV) images that are read back, the
    /// multisampled colour when MSAA is on, depth at every sample, and the readback buffer.
    pub fn allocations(&self) -> Vec<(String, u64)> {
        let pixels = u64::from(self.width) * u64::from(self.height);
        let samples = u64::from(self.msaa);
        let color = self.color.bytes() as u64;
        let mut all = vec![(format!("colour image ({:?})", self.color), pixels * color)];
        if self.aov {
            for name in ["position", "normal"] {
                let what = format!("{name} image ({AOV_FORMAT:?})");
                all.push((what, pixels * AOV_PIXEL_BYTES));
            }
        }
        if self.msaa > 1 {
            let what = format!("{}-sample colour image ({:?})", self.msaa, self.color);
            all.push((what, pixels * samples * color));
        }
        let what = format!("{}-sample depth image (D32)", self.msaa);
        all.push((what, pixels * samples * DEPTH_SAMPLE_BYTES));
        let aovs = if self.aov { 2 * AOV_PIXEL_BYTES } else { 0 };
        all.push(("readback buffer".into(), pixels * (color + aovs)));
        all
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
        let largest = self
            .allocations()
            .into_iter()
            .max_by_key(|(_, bytes)| *bytes);
        if let Some((what, bytes)) = largest
            && bytes > limits.max_allocation
        {
            return Err(RasterError::OutOfMemory {
                what: format!("the {}x{} target's {what}", self.width, self.height),
                requested: bytes,
                limit: Some(limits.max_allocation),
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

    fn bytes(s: &TargetShape) -> Vec<u64> {
        s.allocations().into_iter().map(|(_, b)| b).collect()
    }

    #[test]
    fn allocations_are_every_attachment_and_the_readback() {
        let px = 8192u64 * 8192;
        // Resolve image, 4 samples of RGBA32F (4 GiB), 4 samples of D32, readback.
        let s = shape(8192, 4, false, ColorFormat::Rgba32F);
        assert_eq!(bytes(&s), [px * 16, px * 4 * 16, px * 4 * 4, px * 16]);
        assert_eq!(px * 4 * 16, 4 << 30);
        // No MSAA: colour, two AOV images, depth, and a readback of all three.
        let s = shape(100, 1, true, ColorFormat::Rgba16);
        let px = 100 * 100;
        assert_eq!(bytes(&s), [px * 8, px * 16, px * 16, px * 4, px * 40]);
    }

    #[test]
    fn a_target_over_the_limits_names_both_numbers() {
        let limits = DeviceLimits {
            device: "test GPU".into(),
            max_side: 16384,
            max_allocation: 2 << 30,
        };
        let big = shape(8192, 4, false, ColorFormat::Rgba32F);
        let text = big.check(&limits).unwrap_err().to_string();
        assert!(text.contains("4 GiB (4294967296 bytes)"), "{text}");
        assert!(text.contains("2 GiB (2147483648 bytes)"), "{text}");
        assert!(
            text.contains("8192x8192") && text.contains("4-sample colour"),
            "{text}"
        );
        assert!(text.contains("test GPU"), "{text}");
        // An allocation of exactly the limit is allowed: 8192² RGBA16 at 4 samples is 2 GiB.
        assert!(
            shape(8192, 4, false, ColorFormat::Rgba16)
                .check(&limits)
                .is_ok()
        );
        let wide = TargetShape {
            width: 16385,
            height: 1,
            ..shape(1, 1, false, ColorFormat::Rgba8)
        };
        let text = wide.check(&limits).unwrap_err().to_string();
        assert!(text.contains("16385x1") && text.contains("16384"), "{text}");
    }
}
