//! Errors of the Vulkan renderer. Each says what was wanted and what the machine offers.

use ash::vk;

#[derive(Debug, thiserror::Error)]
pub enum RasterError {
    /// `libvulkan` (the loader) is missing or broken.
    #[error(
        "no Vulkan loader: {0} (install the Vulkan loader, e.g. libvulkan1, and a driver such as Mesa's lavapipe)"
    )]
    NoLoader(String),
    #[error(
        "no Vulkan device with a graphics queue found (install a driver, e.g. Mesa's lavapipe: mesa-vulkan-drivers)"
    )]
    NoDevice,
    #[error("no Vulkan device matches `{wanted}`; available: {available}")]
    DeviceNotFound { wanted: String, available: String },
    #[error("Vulkan {found} on `{what}` is too old: illum needs Vulkan {needed}")]
    TooOld {
        what: String,
        found: String,
        needed: String,
    },
    #[error(
        "MSAA {requested}x is not supported for RGBA32F + D32 on `{device}`; supported: {supported:?}"
    )]
    Msaa {
        requested: u32,
        supported: Vec<u32>,
        device: String,
    },
    #[error("invalid option: {0}")]
    Option(String),
    /// A scene the renderer cannot draw (inconsistent mesh data, zero image size, ...).
    #[error("scene `{scene}`: `{field}`: {message}")]
    Scene {
        scene: String,
        field: String,
        message: String,
    },
    #[error("Vulkan call `{call}` failed: {result}")]
    Vulkan {
        call: &'static str,
        result: vk::Result,
    },
    #[error("GPU memory: {0}")]
    Memory(#[from] gpu_allocator::AllocationError),
    /// An allocation the device refused, or one checked up front against the most it
    /// allocates at once (`limit`: its `maxMemoryAllocationSize`).
    #[error(
        "GPU memory: {what} needs {}{} on `{device}`",
        bytes(*requested),
        match limit {
            Some(l) => format!(
                ", more than the device allocates at once (maxMemoryAllocationSize {})",
                bytes(*l)
            ),
            None => ", which the device could not allocate (out of memory)".into(),
        }
    )]
    OutOfMemory {
        what: String,
        requested: u64,
        limit: Option<u64>,
        device: String,
    },
    /// An image side beyond the device's `maxImageDimension2D`.
    #[error(
        "a {width}x{height} image is larger than `{device}` can render: its largest image side \
         (maxImageDimension2D) is {max}"
    )]
    ImageTooLarge {
        width: u32,
        height: u32,
        max: u32,
        device: String,
    },
    #[error("no SPIR-V compiled for shader variant `{0}`")]
    MissingVariant(String),
    /// Messages from the Khronos validation layer: any of them is a bug in illum.
    #[error("Vulkan validation layer reported {} message(s):\n{}", .0.len(), .0.join("\n"))]
    Validation(Vec<String>),
}

impl RasterError {
    /// True when this machine has no Vulkan loader or no Vulkan device at all: only then does
    /// installing a driver (or rendering with the path tracer instead) help.
    pub fn is_unavailable(&self) -> bool {
        matches!(self, RasterError::NoLoader(_) | RasterError::NoDevice)
    }
}

/// `n` bytes for people, with the exact count: `4 GiB (4294967296 bytes)`.
pub(crate) fn bytes(n: u64) -> String {
    if n < 1024 {
        return crate::units::size_text(n);
    }
    format!("{} ({n} bytes)", crate::units::size_text(n))
}

/// Wraps an `ash` result with the name of the call that produced it.
pub(crate) trait VkContext<T> {
    fn call(self, call: &'static str) -> Result<T, RasterError>;
}

impl<T> VkContext<T> for Result<T, vk::Result> {
    fn call(self, call: &'static str) -> Result<T, RasterError> {
        self.map_err(|result| RasterError::Vulkan { call, result })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_read_in_binary_units_with_the_exact_count() {
        assert_eq!(bytes(512), "512 bytes");
        assert_eq!(bytes(4 << 30), "4 GiB (4294967296 bytes)");
        assert_eq!(bytes(1536 << 10), "1.5 MiB (1572864 bytes)");
    }

    #[test]
    fn out_of_memory_says_how_much_was_asked_for() {
        let e = RasterError::OutOfMemory {
            what: "image `depth`".into(),
            requested: 1 << 30,
            limit: None,
            device: "llvmpipe".into(),
        };
        let text = e.to_string();
        assert!(text.contains("1 GiB (1073741824 bytes)"), "{text}");
        assert!(
            text.contains("out of memory") && text.contains("llvmpipe"),
            "{text}"
        );
        assert!(!e.is_unavailable());
        assert!(RasterError::NoDevice.is_unavailable());
        assert!(RasterError::NoLoader("gone".into()).is_unavailable());
    }
}
