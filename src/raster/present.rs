//! Presentation for `illum view`: a Vulkan surface and swapchain for a window, into which an
//! already rendered 8-bit RGBA frame (row 0 at the top) is copied and presented.
//!
//! The renderer itself stays offscreen ([`Renderer`](super::Renderer)); the presenter only
//! uploads the frame into a host-visible staging buffer and records a buffer-to-image copy into
//! the acquired swapchain image, so what the window shows is byte for byte what a PNG written
//! with the same display transform holds. It has its own instance and device (with the surface
//! and swapchain extensions the offscreen renderer does not need); on lavapipe both are the
//! same CPU device. One frame is in flight at a time.

use ash::vk;
use raw_window_handle::{RawDisplayHandle, RawWindowHandle};

use super::commands::{ImageUse, begin_one_time, color_copy, color_range, transition};
use super::context::{candidates, choose};
use super::error::{RasterError, VkContext};
use super::host_buffer::{HostBuffer, copy_swapping_red_blue};
use super::overlay_ui::{Overlay, UiFrame};
use super::present_surface::{Base, create_base};

/// A window's swapchain and what it takes to copy frames into it.
pub struct Presenter {
    physical: vk::PhysicalDevice,
    device: ash::Device,
    queue: vk::Queue,
    swapchain_loader: ash::khr::swapchain::Device,
    swapchain: vk::SwapchainKHR,
    images: Vec<vk::Image>,
    /// One per swapchain image: the copy's completion, waited on by the present.
    copied: Vec<vk::Semaphore>,
    extent: vk::Extent2D,
    /// A B8G8R8A8 swapchain: red and blue swap on upload.
    bgra: bool,
    command_pool: vk::CommandPool,
    command_buffer: vk::CommandBuffer,
    acquired: vk::Semaphore,
    fence: vk::Fence,
    staging: Option<HostBuffer>,
    /// A window capture's read back.
    capture: Option<HostBuffer>,
    format: vk::Format,
    /// The swapchain images can be read back (`TRANSFER_SRC` usage).
    can_capture: bool,
    /// The editing panel's renderer, made at the first frame that draws it.
    overlay: Option<Overlay>,
    /// The swapchain no longer matches the window: recreate before the next frame.
    stale: bool,
    wanted: vk::Extent2D,
    device_name: String,
    base: Base,
}

impl Presenter {
    /// Creates a surface for the window and a swapchain of `width` x `height` (the window's
    /// inner size in pixels). `device`: as [`RasterOptions::device`](super::RasterOptions).
    /// With `validation`, the Khronos layer's messages fail [`Presenter::present`].
    pub fn new(
        display: RawDisplayHandle,
        window: RawWindowHandle,
        width: u32,
        height: u32,
        device: Option<&str>,
        validation: bool,
    ) -> Result<Self, RasterError> {
        let base = create_base(display, window, validation)?;
        let chosen = choose(candidates(&base.instance)?, device)?;
        let family = chosen.queue_family.expect("checked by choose");
        // SAFETY: a query on a live instance and surface.
        let presents = unsafe {
            base.surface_loader.get_physical_device_surface_support(
                chosen.physical,
                family,
                base.surface,
            )
        }
        .call("vkGetPhysicalDeviceSurfaceSupportKHR")?;
        if !presents {
            return Err(RasterError::Option(format!(
                "`{}` cannot present to this window",
                chosen.info.name
            )));
        }
        let priorities = [1.0f32];
        let queues = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(family)
            .queue_priorities(&priorities)];
        let device_extensions = [ash::khr::swapchain::NAME.as_ptr()];
        let info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queues)
            .enabled_extension_names(&device_extensions);
        // SAFETY: valid create info for a physical device of this instance.
        let device = unsafe { base.instance.create_device(chosen.physical, &info, None) }
            .call("vkCreateDevice (window)")?;
        let queue = unsafe { device.get_device_queue(family, 0) };
        let swapchain_loader = ash::khr::swapchain::Device::new(&base.instance, &device);
        let mut this = Self {
            physical: chosen.physical,
            queue,
            swapchain_loader,
            swapchain: vk::SwapchainKHR::null(),
            images: Vec::new(),
            copied: Vec::new(),
            extent: vk::Extent2D::default(),
            bgra: true,
            command_pool: vk::CommandPool::null(),
            command_buffer: vk::CommandBuffer::null(),
            acquired: vk::Semaphore::null(),
            fence: vk::Fence::null(),
            staging: None,
            capture: None,
            format: vk::Format::UNDEFINED,
            can_capture: false,
            overlay: None,
            stale: true,
            wanted: vk::Extent2D { width, height },
            device_name: chosen.info.name.clone(),
            device,
            base,
        };
        let d = &this.device;
        // SAFETY: valid create infos on a live device; Drop destroys them.
        unsafe {
            this.command_pool = d
                .create_command_pool(
                    &vk::CommandPoolCreateInfo::default()
                        .queue_family_index(family)
                        .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER),
                    None,
                )
                .call("vkCreateCommandPool")?;
            this.command_buffer = d
                .allocate_command_buffers(
                    &vk::CommandBufferAllocateInfo::default()
                        .command_pool(this.command_pool)
                        .level(vk::CommandBufferLevel::PRIMARY)
                        .command_buffer_count(1),
                )
                .call("vkAllocateCommandBuffers")?[0];
            this.acquired = d
                .create_semaphore(&vk::SemaphoreCreateInfo::default(), None)
                .call("vkCreateSemaphore")?;
            this.fence = d
                .create_fence(
                    &vk::FenceCreateInfo::default().flags(vk::FenceCreateFlags::SIGNALED),
                    None,
                )
                .call("vkCreateFence")?;
        }
        this.recreate()?;
        Ok(this)
    }

    /// The device presenting, for logs.
    pub fn device_name(&self) -> &str {
        &self.device_name
    }

    /// The swapchain's size in pixels: frames of another size are copied into its top-left
    /// corner, the rest cleared to black.
    pub fn extent(&self) -> (u32, u32) {
        (self.extent.width, self.extent.height)
    }

    /// The window changed size: the next frame recreates the swapchain.
    pub fn resize(&mut self, width: u32, height: u32) {
        self.wanted = vk::Extent2D { width, height };
        self.stale = true;
    }

    fn destroy_swapchain(&mut self) {
        // SAFETY: the device is idle (callers wait) and nothing else uses these.
        unsafe {
            for s in self.copied.drain(..) {
                self.device.destroy_semaphore(s, None);
            }
            self.swapchain_loader
                .destroy_swapchain(self.swapchain, None);
        }
        self.swapchain = vk::SwapchainKHR::null();
        self.images.clear();
    }

    fn recreate(&mut self) -> Result<(), RasterError> {
        // SAFETY: waiting for idle before destroying what the GPU may still use.
        unsafe { self.device.device_wait_idle() }.call("vkDeviceWaitIdle")?;
        self.destroy_swapchain();
        let (surface, loader) = (self.base.surface, &self.base.surface_loader);
        // SAFETY: queries on a live physical device and surface.
        let caps =
            unsafe { loader.get_physical_device_surface_capabilities(self.physical, surface) }
                .call("vkGetPhysicalDeviceSurfaceCapabilitiesKHR")?;
        let formats = unsafe { loader.get_physical_device_surface_formats(self.physical, surface) }
            .call("vkGetPhysicalDeviceSurfaceFormatsKHR")?;
        // UNORM, not SRGB: the frame's bytes are already display values (as in a PNG).
        let format = formats
            .iter()
            .find(|f| f.format == vk::Format::B8G8R8A8_UNORM)
            .or_else(|| {
                formats
                    .iter()
                    .find(|f| f.format == vk::Format::R8G8B8A8_UNORM)
            })
            .copied()
            .ok_or_else(|| {
                RasterError::Option(format!(
                    "the window surface offers no 8-bit UNORM format on `{}` (has {:?})",
                    self.device_name,
                    formats.iter().map(|f| f.format).collect::<Vec<_>>()
                ))
            })?;
        if !caps
            .supported_usage_flags
            .contains(vk::ImageUsageFlags::TRANSFER_DST)
        {
            return Err(RasterError::Option(format!(
                "the window surface on `{}` cannot be copied into (no TRANSFER_DST usage)",
                self.device_name
            )));
        }
        self.bgra = format.format == vk::Format::B8G8R8A8_UNORM;
        if self
            .overlay
            .as_ref()
            .is_some_and(|o| !o.fits(format.format))
        {
            self.overlay = None;
        }
        self.format = format.format;
        self.can_capture = caps
            .supported_usage_flags
            .contains(vk::ImageUsageFlags::TRANSFER_SRC);
        let mut usage = vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::COLOR_ATTACHMENT;
        if self.can_capture {
            usage |= vk::ImageUsageFlags::TRANSFER_SRC;
        }
        let extent = if caps.current_extent.width != u32::MAX {
            caps.current_extent
        } else {
            vk::Extent2D {
                width: self
                    .wanted
                    .width
                    .clamp(caps.min_image_extent.width, caps.max_image_extent.width),
                height: self
                    .wanted
                    .height
                    .clamp(caps.min_image_extent.height, caps.max_image_extent.height),
            }
        };
        if extent.width == 0 || extent.height == 0 {
            // Minimised: nothing to present until the window has a size again.
            self.extent = extent;
            return Ok(());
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
        // SAFETY: valid create info for this device's surface.
        self.swapchain = unsafe { self.swapchain_loader.create_swapchain(&info, None) }
            .call("vkCreateSwapchainKHR")?;
        self.images = unsafe { self.swapchain_loader.get_swapchain_images(self.swapchain) }
            .call("vkGetSwapchainImagesKHR")?;
        for _ in 0..self.images.len() {
            let s = unsafe {
                self.device
                    .create_semaphore(&vk::SemaphoreCreateInfo::default(), None)
            }
            .call("vkCreateSemaphore")?;
            self.copied.push(s);
        }
        if let Some(o) = &mut self.overlay {
            o.set_images(&self.images, extent)?;
        }
        self.extent = extent;
        self.stale = false;
        Ok(())
    }

    fn ensure_staging(&mut self, size: u64) -> Result<*mut u8, RasterError> {
        if let Some(s) = &self.staging
            && s.size >= size
        {
            return Ok(s.mapped);
        }
        self.free_staging();
        let buffer = self.host_buffer(size, vk::BufferUsageFlags::TRANSFER_SRC)?;
        Ok(self.staging.insert(buffer).mapped)
    }

    fn host_buffer(
        &self,
        size: u64,
        usage: vk::BufferUsageFlags,
    ) -> Result<HostBuffer, RasterError> {
        HostBuffer::new(
            &self.base.instance,
            self.physical,
            &self.device,
            size,
            usage,
            &self.device_name,
        )
    }

    fn free_staging(&mut self) {
        // The fence was waited on, so no copy uses them.
        for b in [self.staging.take(), self.capture.take()]
            .into_iter()
            .flatten()
        {
            b.destroy(&self.device);
        }
    }

    /// Makes the panel's renderer for the current swapchain, once.
    fn ensure_overlay(&mut self) -> Result<&mut Overlay, RasterError> {
        if self.overlay.is_none() {
            let mut o = Overlay::new(
                &self.base.instance,
                self.physical,
                &self.device,
                self.format,
            )?;
            o.set_images(&self.images, self.extent)?;
            self.overlay = Some(o);
        }
        Ok(self.overlay.as_mut().expect("just made"))
    }

    fn check_validation(&self) -> Result<(), RasterError> {
        let messages = self
            .base
            .messages
            .lock()
            .map(|mut m| std::mem::take(&mut *m))
            .unwrap_or_default();
        if messages.is_empty() {
            Ok(())
        } else {
            Err(RasterError::Validation(messages))
        }
    }

    /// Shows `rgba` (`width` x `height` 8-bit RGBA, row 0 at the top) in the window. Returns
    /// `Ok(false)` when nothing could be shown this time (minimised window, or a swapchain
    /// that went stale and is recreated on the next call).
    pub fn present(&mut self, rgba: &[u8], width: u32, height: u32) -> Result<bool, RasterError> {
        Ok(self
            .present_with(rgba, width, height, None, false)?
            .is_some())
    }

    /// As [`Presenter::present`], with egui's panel drawn over the frame when `ui` is given;
    /// with `capture`, the swapchain image as presented is read back and returned as 8-bit
    /// RGBA of the swapchain's size (see [`Presenter::extent`]), else an empty vector.
    /// `Ok(None)` when nothing could be shown this time.
    pub fn present_with(
        &mut self,
        rgba: &[u8],
        width: u32,
        height: u32,
        mut ui: Option<&mut UiFrame>,
        capture: bool,
    ) -> Result<Option<Vec<u8>>, RasterError> {
        let bytes = width as u64 * height as u64 * 4;
        if rgba.len() as u64 != bytes {
            return Err(RasterError::Option(format!(
                "a {width}x{height} frame needs {bytes} bytes, not {}",
                rgba.len()
            )));
        }
        if self.stale {
            self.recreate()?;
        }
        let d = self.device.clone();
        // SAFETY: the fence guards the one command buffer, the staging buffer and the
        // panel's textures.
        unsafe {
            d.wait_for_fences(&[self.fence], true, u64::MAX)
                .call("vkWaitForFences")?;
        }
        // The panel's texture changes first, whether or not this frame can be shown: egui
        // sends each only once.
        if let Some(ui) = ui.as_deref_mut() {
            let (queue, pool) = (self.queue, self.command_pool);
            self.ensure_overlay()?.prepare(queue, pool, ui)?;
        }
        if self.swapchain == vk::SwapchainKHR::null() || bytes == 0 {
            return Ok(None);
        }
        if capture && !self.can_capture {
            return Err(RasterError::Option(format!(
                "the window surface on `{}` cannot be read back (no TRANSFER_SRC usage)",
                self.device_name
            )));
        }
        let acquired = unsafe {
            self.swapchain_loader.acquire_next_image(
                self.swapchain,
                u64::MAX,
                self.acquired,
                vk::Fence::null(),
            )
        };
        let index = match acquired {
            Ok((i, suboptimal)) => {
                self.stale |= suboptimal;
                i
            }
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => {
                self.stale = true;
                return Ok(None);
            }
            Err(result) => {
                return Err(RasterError::Vulkan {
                    call: "vkAcquireNextImageKHR",
                    result,
                });
            }
        };
        let mapped = self.ensure_staging(bytes)?;
        // SAFETY: `mapped` holds at least `bytes` bytes and no copy is reading it.
        let dst = unsafe { std::slice::from_raw_parts_mut(mapped, bytes as usize) };
        if self.bgra {
            copy_swapping_red_blue(dst, rgba);
        } else {
            dst.copy_from_slice(rgba);
        }
        let (full_w, full_h) = (self.extent.width, self.extent.height);
        let capture_bytes = full_w as u64 * full_h as u64 * 4;
        if capture && self.capture.as_ref().is_none_or(|c| c.size < capture_bytes) {
            if let Some(old) = self.capture.take() {
                old.destroy(&self.device);
            }
            self.capture =
                Some(self.host_buffer(capture_bytes, vk::BufferUsageFlags::TRANSFER_DST)?);
        }

        let image = self.images[index as usize];
        let staging = self.staging.as_ref().expect("just made").buffer;
        let cb = self.command_buffer;
        let range = color_range(1);
        let copy_w = width.min(self.extent.width);
        let copy_h = height.min(self.extent.height);
        // SAFETY: the command buffer is idle (fence waited); every handle is live.
        unsafe {
            d.reset_fences(&[self.fence]).call("vkResetFences")?;
            begin_one_time(&d, cb)?;
            // The acquire semaphore is waited for at the transfer stage: the transition out
            // of UNDEFINED must come after it, so its first scope is that stage too.
            let acquired = ImageUse {
                stage: vk::PipelineStageFlags::TRANSFER,
                ..ImageUse::DISCARD
            };
            transition(&d, cb, image, range, acquired, ImageUse::TRANSFER_DST);
            if copy_w < self.extent.width || copy_h < self.extent.height {
                d.cmd_clear_color_image(
                    cb,
                    image,
                    vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                    &vk::ClearColorValue {
                        float32: [0.0, 0.0, 0.0, 1.0],
                    },
                    &[range],
                );
                transition(
                    &d,
                    cb,
                    image,
                    range,
                    ImageUse::TRANSFER_DST,
                    ImageUse::TRANSFER_DST,
                );
            }
            if copy_w > 0 && copy_h > 0 {
                let region = color_copy(0, 0, width, (copy_w, copy_h));
                d.cmd_copy_buffer_to_image(
                    cb,
                    staging,
                    image,
                    vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                    &[region],
                );
            }
            // Where the image is now: copied into, or drawn over by the panel.
            let mut now = ImageUse::TRANSFER_DST;
            if let (Some(ui), Some(overlay)) = (ui.as_deref(), self.overlay.as_mut()) {
                overlay.record(cb, index as usize, self.extent, ui)?;
                now = ImageUse::COLOR_ATTACHMENT;
            }
            if let Some(target) = self.capture.as_ref().filter(|_| capture) {
                transition(&d, cb, image, range, now, ImageUse::TRANSFER_SRC);
                let region = color_copy(0, 0, 0, (full_w, full_h));
                d.cmd_copy_image_to_buffer(
                    cb,
                    image,
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    target.buffer,
                    &[region],
                );
                // The copy is made visible to the host by the fence; nothing else reads.
                now = ImageUse {
                    access: vk::AccessFlags::empty(),
                    ..ImageUse::TRANSFER_SRC
                };
            }
            transition(&d, cb, image, range, now, ImageUse::PRESENT);
            d.end_command_buffer(cb).call("vkEndCommandBuffer")?;
            let waits = [self.acquired];
            let stages = [vk::PipelineStageFlags::TRANSFER];
            let cbs = [cb];
            let signals = [self.copied[index as usize]];
            d.queue_submit(
                self.queue,
                &[vk::SubmitInfo::default()
                    .wait_semaphores(&waits)
                    .wait_dst_stage_mask(&stages)
                    .command_buffers(&cbs)
                    .signal_semaphores(&signals)],
                self.fence,
            )
            .call("vkQueueSubmit (frame)")?;
            let swapchains = [self.swapchain];
            let indices = [index];
            let presented = self.swapchain_loader.queue_present(
                self.queue,
                &vk::PresentInfoKHR::default()
                    .wait_semaphores(&signals)
                    .swapchains(&swapchains)
                    .image_indices(&indices),
            );
            match presented {
                Ok(suboptimal) => self.stale |= suboptimal,
                Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => self.stale = true,
                Err(result) => {
                    return Err(RasterError::Vulkan {
                        call: "vkQueuePresentKHR",
                        result,
                    });
                }
            }
        }
        self.check_validation()?;
        let Some(target) = self.capture.as_ref().filter(|_| capture) else {
            return Ok(Some(Vec::new()));
        };
        // SAFETY: the fence signals when the copy into `target` is done; it holds
        // `capture_bytes` bytes.
        unsafe {
            d.wait_for_fences(&[self.fence], true, u64::MAX)
                .call("vkWaitForFences (capture)")?;
        }
        let src = unsafe { std::slice::from_raw_parts(target.mapped, capture_bytes as usize) };
        let mut out = vec![0u8; capture_bytes as usize];
        if self.bgra {
            copy_swapping_red_blue(&mut out, src);
        } else {
            out.copy_from_slice(src);
        }
        Ok(Some(out))
    }
}

impl Drop for Presenter {
    fn drop(&mut self) {
        // SAFETY: wait for the GPU, then destroy device-level objects; `base` (instance,
        // surface) drops after this.
        unsafe {
            let _ = self.device.device_wait_idle();
        }
        self.overlay = None;
        self.free_staging();
        self.destroy_swapchain();
        unsafe {
            let d = &self.device;
            d.destroy_fence(self.fence, None);
            d.destroy_semaphore(self.acquired, None);
            d.destroy_command_pool(self.command_pool, None);
            d.destroy_device(None);
        }
    }
}
