//! Bringing the renderer's frame to the host, or leaving it for the presenter: the whole
//! frame (colour and AOVs) copied into the readback buffer after a draw or later on demand,
//! one rectangle of the colour alone (what the viewer's legend darkens and writes over), and
//! the colour image itself, which the [`Presenter`](crate::raster::Presenter) blits into the
//! window without any read back.

use std::sync::Arc;

use ash::vk;

use super::super::commands::{begin_one_time, color_copy, submit_and_wait};
use super::super::context::Context;
use super::super::error::RasterError;
use super::super::readback;
use super::super::target::Target;
use super::Renderer;
use crate::image::Image;

/// The colour image of the renderer's last frame, in `TRANSFER_SRC_OPTIMAL`, complete (the
/// draw waited for the GPU).
pub(in crate::raster) struct DrawnColor {
    pub(in crate::raster) image: vk::Image,
    pub(in crate::raster) extent: vk::Extent2D,
    pub(in crate::raster) format: vk::Format,
}

/// Records the copy of every readable image of `target` into its readback buffer, made
/// visible to the host.
///
/// # Safety
/// `cb` is recording on `d` outside a render pass; the images are in `TRANSFER_SRC_OPTIMAL`.
pub(super) unsafe fn record_whole(d: &ash::Device, cb: vk::CommandBuffer, target: &Target) {
    let (w, h) = (target.extent.width, target.extent.height);
    for (k, img) in target.readable.iter().enumerate() {
        let region = color_copy(target.layer_offset(k), 0, 0, (w, h));
        // SAFETY: the caller's contract.
        unsafe {
            d.cmd_copy_image_to_buffer(
                cb,
                img.image,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                target.readback.buffer,
                &[region],
            );
        }
    }
    // SAFETY: the caller's contract.
    unsafe { record_to_host(d, cb, target.readback.buffer) };
}

/// # Safety
/// `cb` is recording on `d`; `buffer` belongs to `d`.
unsafe fn record_to_host(d: &ash::Device, cb: vk::CommandBuffer, buffer: vk::Buffer) {
    let to_host = vk::BufferMemoryBarrier::default()
        .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
        .dst_access_mask(vk::AccessFlags::HOST_READ)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .buffer(buffer)
        .size(vk::WHOLE_SIZE);
    // SAFETY: the caller's contract.
    unsafe {
        d.cmd_pipeline_barrier(
            cb,
            vk::PipelineStageFlags::TRANSFER,
            vk::PipelineStageFlags::HOST,
            vk::DependencyFlags::empty(),
            &[],
            &[to_host],
            &[],
        );
    }
}

impl Renderer {
    fn drawn_target(&self) -> Result<&Target, RasterError> {
        self.target
            .as_ref()
            .ok_or_else(|| RasterError::Option("nothing drawn yet".into()))
    }

    /// Records `record` alone in the command buffer and waits for it.
    fn copy_now(
        &self,
        record: impl FnOnce(&ash::Device, vk::CommandBuffer, &Target),
    ) -> Result<(), RasterError> {
        let target = self.drawn_target()?;
        let (d, cb) = (&self.ctx.device, self.command_buffer);
        // SAFETY: the command buffer is idle (every submit waits on the fence); the target's
        // images are in TRANSFER_SRC_OPTIMAL since its render pass ended.
        unsafe {
            begin_one_time(d, cb)?;
            record(d, cb, target);
            submit_and_wait(d, self.ctx.queue, cb, self.fence)?;
        }
        self.check_validation()
    }

    /// Copies the last frame into the readback buffer, if [`Renderer::draw_on_gpu`] left it
    /// on the GPU, so that [`Renderer::read_back`] can read it.
    pub fn copy_back(&mut self) -> Result<(), RasterError> {
        if !self.copied {
            // SAFETY: as `copy_now` records it.
            self.copy_now(|d, cb, target| unsafe { record_whole(d, cb, target) })?;
            self.copied = true;
        }
        Ok(())
    }

    /// The colour of the last frame's rectangle from (`x`, `y`), `width` x `height` pixels
    /// (clipped to the frame; 0 x 0 when nothing is left), read back alone: as
    /// [`Renderer::read_back`]'s image there.
    pub fn read_region(
        &mut self,
        x: u32,
        y: u32,
        width: u32,
        height: u32,
    ) -> Result<Image, RasterError> {
        let extent = self.drawn_target()?.extent;
        let x = x.min(extent.width);
        let y = y.min(extent.height);
        let (width, height) = (width.min(extent.width - x), height.min(extent.height - y));
        if width == 0 || height == 0 {
            return Ok(Image {
                width: 0,
                height: 0,
                pixels: Vec::new(),
            });
        }
        self.copy_now(|d, cb, target| {
            let region = color_copy(0, 0, 0, (width, height)).image_offset(vk::Offset3D {
                x: x as i32,
                y: y as i32,
                z: 0,
            });
            // SAFETY: as `copy_now` records it; the rectangle lies inside the image.
            unsafe {
                d.cmd_copy_image_to_buffer(
                    cb,
                    target.readable[0].image,
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    target.readback.buffer,
                    &[region],
                );
                record_to_host(d, cb, target.readback.buffer);
            }
        })?;
        // The buffer's start now holds the rectangle, not the frame.
        self.copied = false;
        let target = self.drawn_target()?;
        target.readback.sync_host(false)?;
        let bytes = width as usize * height as usize * target.color.bytes();
        let pixels = readback::pixels(&target.readback.mapped()?[..bytes], target.color);
        Ok(Image {
            width,
            height,
            pixels,
        })
    }

    /// The colour image of the last frame, for the presenter's blit.
    pub(in crate::raster) fn drawn_color(&self) -> Option<DrawnColor> {
        self.target.as_ref().map(|t| DrawnColor {
            image: t.readable[0].image,
            extent: t.extent,
            format: t.color.vk(),
        })
    }

    pub(in crate::raster) fn context(&self) -> &Arc<Context> {
        &self.ctx
    }
}
