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
    #[error("no SPIR-V compiled for shader variant `{0}`")]
    MissingVariant(String),
    /// Messages from the Khronos validation layer: any of them is a bug in illum.
    #[error("Vulkan validation layer reported {} message(s):\n{}", .0.len(), .0.join("\n"))]
    Validation(Vec<String>),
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
