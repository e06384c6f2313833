//! Presentation for `illum view`: a Vulkan surface and swapchain for a window, on the
//! renderer's own device ([`Renderer::for_window`]), into which each frame goes on the GPU.
//!
//! A frame ([`Frame`]) is the renderer's last image blitted into the acquired swapchain image
//! (converted to its 8-bit format, nothing read back), and/or 8-bit RGBA pixels from the host
//! copied over it (the whole picture composed on the CPU, or just the legend's band), then
//! the editing panel drawn on top, and the image read back when a capture is asked for. One
//! frame is in flight at a time (see src/raster/present_record.rs for the commands).

use std::sync::Arc;

use ash::vk;
use raw_window_handle::{RawDisplayHandle, RawWindowHandle};

use super::context::Context;
use super::error::{RasterError, VkContext};
use super::host_buffer::{HostBuffer, copy_swapping_red_blue};
use super::overlay_ui::{Overlay, UiFrame};
use super::present_record::Recording;
use super::present_surface::{Base, create_base};
use super::renderer::Renderer;
use super::swapchain::Swapchain;

/// What one frame shows, from the top-left corner; the rest of the window is black.
pub struct Frame<'a> {
    /// The renderer's last frame ([`Renderer::draw_on_gpu`] or [`Renderer::draw`]), blitted
    /// into the window on the GPU: see [`Presenter::can_show`].
    pub local: Option<&'a Renderer>,
    /// 8-bit RGBA pixels copied over it.
    pub patch: Option<Patch<'a>>,
}

/// 8-bit RGBA pixels, row 0 at the top, for the rectangle at (`x`, `y`) of the window.
pub struct Patch<'a> {
    pub rgba: &'a [u8],
    pub x: u32,
    pub y: u32,
    pub width: u32,
    pub height: u32,
}

/// A window's swapchain and what it takes to put frames into it.
pub struct Presenter {
    loader: ash::khr::swapchain::Device,
    swapchain: Option<Swapchain>,
    command_pool: vk::CommandPool,
    command_buffer: vk::CommandBuffer,
    acquired: vk::Semaphore,
    fence: vk::Fence,
    staging: Option<HostBuffer>,
    /// A window capture's read back.
    capture: Option<HostBuffer>,
    /// The editing panel's renderer, made at the first frame that draws it.
    overlay: Option<Overlay>,
    /// The swapchain no longer matches the window: recreate before the next frame.
    stale: bool,
    wanted: vk::Extent2D,
    base: Base,
}

impl Presenter {
    /// Creates a surface for the window and a swapchain of `width` x `height` (the window's
    /// inner size in pixels) on `renderer`'s device, which must come from
    /// [`Renderer::for_window`] with the same `display`. With validation on (the renderer's),
    /// the layer's messages fail [`Presenter::present`].
    pub fn new(
        renderer: &Renderer,
        display: RawDisplayHandle,
        window: RawWindowHandle,
        width: u32,
        height: u32,
    ) -> Result<Self, RasterError> {
        let ctx = renderer.context();
        let base = create_base(ctx, display, window)?;
        // SAFETY: a query on a live instance and surface.
        let presents = unsafe {
            base.surface_loader.get_physical_device_surface_support(
                ctx.physical,
                ctx.queue_family,
                base.surface,
            )
        }
        .call("vkGetPhysicalDeviceSurfaceSupportKHR")?;
        if !presents {
            return Err(RasterError::Option(format!(
                "`{}` cannot present to this window",
                ctx.info.name
            )));
        }
        let loader = ash::khr::swapchain::Device::new(&ctx.instance, &ctx.device);
        let mut this = Self {
            loader,
            swapchain: None,
            command_pool: vk::CommandPool::null(),
            command_buffer: vk::CommandBuffer::null(),
            acquired: vk::Semaphore::null(),
            fence: vk::Fence::null(),
            staging: None,
            capture: None,
            overlay: None,
            stale: true,
            wanted: vk::Extent2D { width, height },
            base,
        };
        let d = &this.base.ctx.device;
        // SAFETY: valid create infos on a live device; Drop destroys them.
        unsafe {
            this.command_pool = d
                .create_command_pool(
                    &vk::CommandPoolCreateInfo::default()
                        .queue_family_index(ctx.queue_family)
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

    fn ctx(&self) -> &Arc<Context> {
        &self.base.ctx
    }

    /// The device presenting, for logs.
    pub fn device_name(&self) -> &str {
        &self.ctx().info.name
    }

    /// The swapchain's size in pixels: frames of another size go into its top-left corner,
    /// the rest cleared to black.
    pub fn extent(&self) -> (u32, u32) {
        self.swapchain
            .as_ref()
            .map_or((0, 0), |s| (s.extent.width, s.extent.height))
    }

    /// The window changed size: the next frame recreates the swapchain.
    pub fn resize(&mut self, width: u32, height: u32) {
        self.wanted = vk::Extent2D { width, height };
        self.stale = true;
    }

    /// Whether [`Frame::local`] can show `renderer`'s frames here: it shares this device and
    /// the device blits its colour format into the swapchain's. Otherwise compose on the CPU.
    /// Asked before the renderer's first frame too: it depends on its colour format alone.
    pub fn can_show(&self, renderer: &Renderer) -> bool {
        let Some(swapchain) = &self.swapchain else {
            return false;
        };
        let format = renderer.options().color_format.vk();
        Arc::ptr_eq(renderer.context(), self.ctx()) && swapchain.can_blit_from(&self.base, format)
    }

    fn recreate(&mut self) -> Result<(), RasterError> {
        // SAFETY: waiting for idle before destroying what the GPU may still use.
        unsafe { self.ctx().device.device_wait_idle() }.call("vkDeviceWaitIdle")?;
        let old = self.swapchain.take();
        let swapchain = Swapchain::create(&self.base, &self.loader, old, self.wanted)?;
        if self
            .overlay
            .as_ref()
            .is_some_and(|o| !o.fits(swapchain.format))
        {
            self.overlay = None;
        }
        if let Some(o) = &mut self.overlay {
            o.set_images(&swapchain.images, swapchain.extent)?;
        }
        self.stale = swapchain.handle == vk::SwapchainKHR::null();
        self.swapchain = Some(swapchain);
        Ok(())
    }

    fn host_buffer(
        &self,
        size: u64,
        usage: vk::BufferUsageFlags,
    ) -> Result<HostBuffer, RasterError> {
        let ctx = self.ctx();
        HostBuffer::new(
            &ctx.instance,
            ctx.physical,
            &ctx.device,
            size,
            usage,
            &ctx.info.name,
        )
    }

    /// `slot` holding a buffer of at least `size` bytes (made anew when smaller); the fence
    /// was waited on, so no command uses the old one.
    fn ensure(
        &self,
        slot: &mut Option<HostBuffer>,
        size: u64,
        usage: vk::BufferUsageFlags,
    ) -> Result<(), RasterError> {
        if slot.as_ref().is_none_or(|b| b.size < size) {
            if let Some(old) = slot.take() {
                old.destroy(&self.ctx().device);
            }
            *slot = Some(self.host_buffer(size.max(1), usage)?);
        }
        Ok(())
    }

    /// Makes the panel's renderer for the current swapchain, once.
    fn ensure_overlay(&mut self) -> Result<&mut Overlay, RasterError> {
        if self.overlay.is_none() {
            let ctx = self.base.ctx.clone();
            let swapchain = self.swapchain.as_ref().expect("made in new");
            let mut o = Overlay::new(&ctx.instance, ctx.physical, &ctx.device, swapchain.format)?;
            o.set_images(&swapchain.images, swapchain.extent)?;
            self.overlay = Some(o);
        }
        Ok(self.overlay.as_mut().expect("just made"))
    }

    fn check_validation(&self) -> Result<(), RasterError> {
        let messages = self.ctx().take_messages();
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
        let patch = Patch {
            rgba,
            x: 0,
            y: 0,
            width,
            height,
        };
        let frame = Frame {
            local: None,
            patch: Some(patch),
        };
        Ok(self.present_with(&frame, None, false)?.is_some())
    }

    /// Shows `frame`, with egui's panel drawn over it when `ui` is given; with `capture`, the
    /// swapchain image as presented is read back and returned as 8-bit RGBA of the
    /// swapchain's size (see [`Presenter::extent`]), else an empty vector. `Ok(None)` when
    /// nothing could be shown this time.
    pub fn present_with(
        &mut self,
        frame: &Frame<'_>,
        mut ui: Option<&mut UiFrame>,
        capture: bool,
    ) -> Result<Option<Vec<u8>>, RasterError> {
        if let Some(p) = &frame.patch {
            let bytes = p.width as u64 * p.height as u64 * 4;
            if p.rgba.len() as u64 != bytes {
                return Err(RasterError::Option(format!(
                    "a {}x{} patch needs {bytes} bytes, not {}",
                    p.width,
                    p.height,
                    p.rgba.len()
                )));
            }
        }
        if frame.local.is_some_and(|r| !self.can_show(r)) {
            return Err(RasterError::Option(
                "this renderer's frames cannot be blitted into the window".into(),
            ));
        }
        if self.stale {
            self.recreate()?;
        }
        let t0 = std::time::Instant::now();
        let d = self.ctx().device.clone();
        // SAFETY: the fence guards the one command buffer, the host buffers and the panel's
        // textures.
        unsafe { d.wait_for_fences(&[self.fence], true, u64::MAX) }.call("vkWaitForFences")?;
        // The panel's texture changes first, whether or not this frame can be shown: egui
        // sends each only once.
        if let Some(ui) = ui.as_deref_mut() {
            let (queue, pool) = (self.ctx().queue, self.command_pool);
            self.ensure_overlay()?.prepare(queue, pool, ui)?;
        }
        let swapchain = self.swapchain.as_ref().expect("made in new");
        if swapchain.handle == vk::SwapchainKHR::null() {
            return Ok(None);
        }
        if capture && !swapchain.can_capture {
            return Err(RasterError::Option(format!(
                "the window surface on `{}` cannot be read back (no TRANSFER_SRC usage)",
                self.device_name()
            )));
        }
        // SAFETY: a live swapchain; the semaphore is unsignalled (its last wait completed).
        let acquired = unsafe {
            self.loader.acquire_next_image(
                swapchain.handle,
                u64::MAX,
                self.acquired,
                vk::Fence::null(),
            )
        };
        let index = match acquired {
            Ok((i, suboptimal)) => {
                self.stale |= suboptimal;
                i as usize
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
        let t1 = std::time::Instant::now();
        let (full_w, full_h) = self.extent();
        let capture_bytes = full_w as u64 * full_h as u64 * 4;
        let mut staging = self.staging.take();
        let mut captured = self.capture.take();
        if let Some(p) = &frame.patch {
            let bytes = p.rgba.len() as u64;
            self.ensure(&mut staging, bytes, vk::BufferUsageFlags::TRANSFER_SRC)?;
            let buffer = staging.as_ref().expect("just made");
            // SAFETY: the buffer holds at least `bytes` bytes and no copy is reading it.
            let dst = unsafe { std::slice::from_raw_parts_mut(buffer.mapped, bytes as usize) };
            if self.swapchain.as_ref().expect("made in new").bgra {
                copy_swapping_red_blue(dst, p.rgba);
            } else {
                dst.copy_from_slice(p.rgba);
            }
        }
        if capture {
            self.ensure(
                &mut captured,
                capture_bytes,
                vk::BufferUsageFlags::TRANSFER_DST,
            )?;
        }
        self.staging = staging;
        self.capture = captured;
        let swapchain = self.swapchain.as_ref().expect("made in new");
        let recording = Recording {
            d: &d,
            cb: self.command_buffer,
            image: swapchain.images[index],
            extent: swapchain.extent,
        };
        // SAFETY: the command buffer is idle (fence waited); every handle is live.
        unsafe {
            d.reset_fences(&[self.fence]).call("vkResetFences")?;
            let staging = self.staging.as_ref().map(|b| b.buffer);
            let target = self.capture.as_ref().filter(|_| capture).map(|b| b.buffer);
            let ui = ui.as_deref().zip(self.overlay.as_mut());
            recording.record(frame, staging, ui.map(|(u, o)| (u, o, index)), target)?;
            let waits = [self.acquired];
            let stages = [vk::PipelineStageFlags::TRANSFER];
            let cbs = [self.command_buffer];
            let signals = [swapchain.ready[index]];
            d.queue_submit(
                self.ctx().queue,
                &[vk::SubmitInfo::default()
                    .wait_semaphores(&waits)
                    .wait_dst_stage_mask(&stages)
                    .command_buffers(&cbs)
                    .signal_semaphores(&signals)],
                self.fence,
            )
            .call("vkQueueSubmit (frame)")?;
            let t2 = std::time::Instant::now();
            let swapchains = [swapchain.handle];
            let indices = [index as u32];
            let presented = self.loader.queue_present(
                self.ctx().queue,
                &vk::PresentInfoKHR::default()
                    .wait_semaphores(&signals)
                    .swapchains(&swapchains)
                    .image_indices(&indices),
            );
            log::trace!(
                "present: wait + acquire {:.1} ms, record + submit {:.1} ms, present {:.1} ms",
                (t1 - t0).as_secs_f64() * 1e3,
                (t2 - t1).as_secs_f64() * 1e3,
                t2.elapsed().as_secs_f64() * 1e3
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
        unsafe { d.wait_for_fences(&[self.fence], true, u64::MAX) }
            .call("vkWaitForFences (capture)")?;
        let src = unsafe { std::slice::from_raw_parts(target.mapped, capture_bytes as usize) };
        let mut out = vec![0u8; capture_bytes as usize];
        if self.swapchain.as_ref().expect("made in new").bgra {
            copy_swapping_red_blue(&mut out, src);
        } else {
            out.copy_from_slice(src);
        }
        Ok(Some(out))
    }
}

impl Drop for Presenter {
    fn drop(&mut self) {
        // SAFETY: wait for the GPU, then destroy what this made; `base` (the surface, then
        // the shared context's Arc) drops after this.
        let d = self.base.ctx.device.clone();
        unsafe {
            let _ = d.device_wait_idle();
        }
        self.overlay = None;
        for b in [self.staging.take(), self.capture.take()]
            .into_iter()
            .flatten()
        {
            b.destroy(&d);
        }
        if let Some(s) = self.swapchain.take() {
            s.destroy(&d, &self.loader);
        }
        unsafe {
            d.destroy_fence(self.fence, None);
            d.destroy_semaphore(self.acquired, None);
            d.destroy_command_pool(self.command_pool, None);
        }
    }
}
