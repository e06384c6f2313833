//! The commands of one presented frame, into the acquired swapchain image: black where the
//! frame does not reach, the renderer's colour image blitted in (the GPU converts it to the
//! swapchain's 8-bit format, rounding to nearest as the PNG writer does), the host's pixels
//! copied over it, the editing panel's render pass, the capture's copy back, and the move to
//! `PRESENT_SRC_KHR`.
//!
//! The renderer's image needs no barrier here: its draw was submitted before this frame on
//! the same queue (it may still be running), and its render pass's external dependencies
//! order this frame's transfer reads after the colour writes (and the next draw's writes
//! after them).

use ash::vk;

use super::commands::{ImageUse, begin_one_time, color_copy, color_range, transition};
use super::error::{RasterError, VkContext};
use super::overlay_ui::{Overlay, UiFrame};
use super::present::Frame;

/// The command buffer of a frame and the swapchain image it fills.
pub(super) struct Recording<'a> {
    pub(super) d: &'a ash::Device,
    pub(super) cb: vk::CommandBuffer,
    pub(super) image: vk::Image,
    pub(super) extent: vk::Extent2D,
}

impl Recording<'_> {
    /// Records `frame` (its patch's pixels already in `staging`), the panel (`ui`, its
    /// overlay and the swapchain image's index) and the capture into `capture`.
    ///
    /// # Safety
    /// `cb` is idle; every handle is live and belongs to `d`; `staging` and `capture` are
    /// large enough for the patch and the whole image.
    pub(super) unsafe fn record(
        &self,
        frame: &Frame<'_>,
        staging: Option<vk::Buffer>,
        ui: Option<(&UiFrame, &mut Overlay, usize)>,
        capture: Option<vk::Buffer>,
    ) -> Result<(), RasterError> {
        let (d, cb, image, extent) = (self.d, self.cb, self.image, self.extent);
        let range = color_range(1);
        let clip = |x: u32, y: u32, w: u32, h: u32| {
            let w = w.min(extent.width.saturating_sub(x));
            let h = h.min(extent.height.saturating_sub(y));
            (w > 0 && h > 0).then_some((w, h))
        };
        let local = frame.local.and_then(|r| r.drawn_color());
        let covers = |w: u32, h: u32| w >= extent.width && h >= extent.height;
        let covered = local
            .as_ref()
            .is_some_and(|l| covers(l.extent.width, l.extent.height))
            || frame
                .patch
                .as_ref()
                .is_some_and(|p| p.x == 0 && p.y == 0 && covers(p.width, p.height));
        // SAFETY: the caller's contract.
        unsafe {
            begin_one_time(d, cb)?;
            // The acquire semaphore is waited for at the transfer stage: the transition out
            // of UNDEFINED must come after it, so its first scope is that stage too.
            let acquired = ImageUse {
                stage: vk::PipelineStageFlags::TRANSFER,
                ..ImageUse::DISCARD
            };
            transition(d, cb, image, range, acquired, ImageUse::TRANSFER_DST);
            // Each transfer write waits for the one before (they may overlap).
            let after_write = || {
                transition(
                    d,
                    cb,
                    image,
                    range,
                    ImageUse::TRANSFER_DST,
                    ImageUse::TRANSFER_DST,
                )
            };
            if !covered {
                let black = vk::ClearColorValue {
                    float32: [0.0, 0.0, 0.0, 1.0],
                };
                let layout = vk::ImageLayout::TRANSFER_DST_OPTIMAL;
                d.cmd_clear_color_image(cb, image, layout, &black, &[range]);
                after_write();
            }
            if let Some(l) = &local
                && let Some((w, h)) = clip(0, 0, l.extent.width, l.extent.height)
            {
                let corner = vk::Offset3D {
                    x: w as i32,
                    y: h as i32,
                    z: 1,
                };
                let layers = vk::ImageSubresourceLayers::default()
                    .aspect_mask(vk::ImageAspectFlags::COLOR)
                    .layer_count(1);
                let region = vk::ImageBlit::default()
                    .src_subresource(layers)
                    .src_offsets([vk::Offset3D::default(), corner])
                    .dst_subresource(layers)
                    .dst_offsets([vk::Offset3D::default(), corner]);
                d.cmd_blit_image(
                    cb,
                    l.image,
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    image,
                    vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                    &[region],
                    vk::Filter::NEAREST,
                );
                after_write();
            }
            if let (Some(p), Some(buffer)) = (&frame.patch, staging)
                && let Some((w, h)) = clip(p.x, p.y, p.width, p.height)
            {
                let region = color_copy(0, 0, p.width, (w, h)).image_offset(vk::Offset3D {
                    x: p.x as i32,
                    y: p.y as i32,
                    z: 0,
                });
                let layout = vk::ImageLayout::TRANSFER_DST_OPTIMAL;
                d.cmd_copy_buffer_to_image(cb, buffer, image, layout, &[region]);
            }
            // Where the image is now: copied into, or drawn over by the panel.
            let mut now = ImageUse::TRANSFER_DST;
            if let Some((ui, overlay, index)) = ui {
                overlay.record(cb, index, extent, ui)?;
                now = ImageUse::COLOR_ATTACHMENT;
            }
            if let Some(target) = capture {
                transition(d, cb, image, range, now, ImageUse::TRANSFER_SRC);
                let region = color_copy(0, 0, 0, (extent.width, extent.height));
                let layout = vk::ImageLayout::TRANSFER_SRC_OPTIMAL;
                d.cmd_copy_image_to_buffer(cb, image, layout, target, &[region]);
                // The copy is made visible to the host by the fence; nothing else reads.
                now = ImageUse {
                    access: vk::AccessFlags::empty(),
                    ..ImageUse::TRANSFER_SRC
                };
            }
            transition(d, cb, image, range, now, ImageUse::PRESENT);
            d.end_command_buffer(cb).call("vkEndCommandBuffer")
        }
    }
}
