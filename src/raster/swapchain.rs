//! The window's swapchain: the surface's 8-bit UNORM format (B8G8R8A8 or R8G8B8A8), FIFO
//! presentation, images that can be copied and blitted into (and read back where the surface
//! allows), and one semaphore per image that the present waits on. Recreated whole when the
//! window changes size.

use ash::vk;

use super::error::{RasterError, VkContext};
use super::present_surface::Base;

pub(super) struct Swapchain {
    pub(super) handle: vk::SwapchainKHR,
    pub(super) images: Vec<vk::Image>,
    /// One per image: the frame's commands are done, waited on by the present.
    pub(super) ready: Vec<vk::Semaphore>,
    /// Zero while the window is minimised (then there is no swapchain).
    pub(super) extent: vk::Extent2D,
    pub(super) format: vk::Format,
    /// A B8G8R8A8 swapchain: red and blue swap on the way in and out.
    pub(super) bgra: bool,
    /// The images can be read back (`TRANSFER_SRC` usage).
    pub(super) can_capture: bool,
}

impl Swapchain {
    /// A swapchain for `base`'s surface of about `wanted` (the surface's own extent where it
    /// has one), replacing `old` (whose device must be idle; it is destroyed first).
    pub(super) fn create(
        base: &Base,
        loader: &ash::khr::swapchain::Device,
        old: Option<Swapchain>,
        wanted: vk::Extent2D,
    ) -> Result<Swapchain, RasterError> {
        if let Some(old) = old {
            old.destroy(&base.ctx.device, loader);
        }
        let (physical, name) = (base.ctx.physical, &base.ctx.info.name);
        let (surface, surfaces) = (base.surface, &base.surface_loader);
        // SAFETY: queries on a live physical device and surface.
        let caps = unsafe { surfaces.get_physical_device_surface_capabilities(physical, surface) }
            .call("vkGetPhysicalDeviceSurfaceCapabilitiesKHR")?;
        let formats = unsafe { surfaces.get_physical_device_surface_formats(physical, surface) }
            .call("vkGetPhysicalDeviceSurfaceFormatsKHR")?;
        // UNORM, not SRGB: the frame's bytes are already display values (as in a PNG).
        let format = [vk::Format::B8G8R8A8_UNORM, vk::Format::R8G8B8A8_UNORM]
            .iter()
            .find_map(|&wanted| formats.iter().find(|f| f.format == wanted))
            .copied()
            .ok_or_else(|| {
                RasterError::Option(format!(
                    "the window surface offers no 8-bit UNORM format on `{name}` (has {:?})",
                    formats.iter().map(|f| f.format).collect::<Vec<_>>()
                ))
            })?;
        // SAFETY: a query on a live physical device and surface.
        let modes =
            unsafe { surfaces.get_physical_device_surface_present_modes(physical, surface) }
                .call("vkGetPhysicalDeviceSurfacePresentModesKHR")?;
        log::debug!("window surface: present modes {modes:?}");
        let usable = caps.supported_usage_flags;
        if !usable.contains(vk::ImageUsageFlags::TRANSFER_DST) {
            return Err(RasterError::Option(format!(
                "the window surface on `{name}` cannot be copied into (no TRANSFER_DST usage)"
            )));
        }
        let can_capture = usable.contains(vk::ImageUsageFlags::TRANSFER_SRC);
        let mut usage = vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::COLOR_ATTACHMENT;
        if can_capture {
            usage |= vk::ImageUsageFlags::TRANSFER_SRC;
        }
        let extent = if caps.current_extent.width != u32::MAX {
            caps.current_extent
        } else {
            let (min, max) = (caps.min_image_extent, caps.max_image_extent);
            vk::Extent2D {
                width: wanted.width.clamp(min.width, max.width),
                height: wanted.height.clamp(min.height, max.height),
            }
        };
        let mut this = Swapchain {
            handle: vk::SwapchainKHR::null(),
            images: Vec::new(),
            ready: Vec::new(),
            extent,
            format: format.format,
            bgra: format.format == vk::Format::B8G8R8A8_UNORM,
            can_capture,
        };
        if extent.width == 0 || extent.height == 0 {
            // Minimised: nothing to present until the window has a size again.
            return Ok(this);
        }
        let mut count = caps.min_image_count + 1;
        if caps.max_image_count > 0 {
            count = count.min(caps.max_image_count);
        }
        let info = vk::SwapchainCreateInfoKHR::default()
            .surface(surface)
            .min_image_count(count)
            .image_format(format.format)
            .image_color_space(format.color_space)
            .image_extent(extent)
            .image_array_layers(1)
            .image_usage(usage)
            .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
            .pre_transform(caps.current_transform)
            .composite_alpha(vk::CompositeAlphaFlagsKHR::OPAQUE)
            .present_mode(vk::PresentModeKHR::FIFO)
            .clipped(true);
        let d = &base.ctx.device;
        // SAFETY: valid create infos for this device's surface; `destroy` frees them.
        unsafe {
            this.handle = loader
                .create_swapchain(&info, None)
                .call("vkCreateSwapchainKHR")?;
            this.images = loader
                .get_swapchain_images(this.handle)
                .call("vkGetSwapchainImagesKHR")?;
            for _ in 0..this.images.len() {
                let s = d
                    .create_semaphore(&vk::SemaphoreCreateInfo::default(), None)
                    .call("vkCreateSemaphore")?;
                this.ready.push(s);
            }
        }
        Ok(this)
    }

    /// Whether the device can blit from an optimally tiled image of `format` into these
    /// images (a format conversion with the copy).
    pub(super) fn can_blit_from(&self, base: &Base, format: vk::Format) -> bool {
        let features = |f| {
            // SAFETY: a query on a live physical device.
            unsafe {
                base.ctx
                    .instance
                    .get_physical_device_format_properties(base.ctx.physical, f)
            }
            .optimal_tiling_features
        };
        features(format).contains(vk::FormatFeatureFlags::BLIT_SRC)
            && features(self.format).contains(vk::FormatFeatureFlags::BLIT_DST)
    }

    /// Destroys the swapchain and its semaphores; the device must be idle.
    pub(super) fn destroy(self, d: &ash::Device, loader: &ash::khr::swapchain::Device) {
        // SAFETY: the caller waited for the device; nothing else uses these.
        unsafe {
            for s in self.ready {
                d.destroy_semaphore(s, None);
            }
            if self.handle != vk::SwapchainKHR::null() {
                loader.destroy_swapchain(self.handle, None);
            }
        }
    }
}
