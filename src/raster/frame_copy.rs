//! Bringing the renderer's frame to the host, or leaving it for the presenter: the whole
//! frame (colour and AOVs) copied into the readback buffer after a draw or later on demand,
//! one rectangle of the colour alone (what the viewer's legend darkens and writes over), and
//! the colour image itself, which the [`Presenter`](crate::raster::Presenter) blits into the
//! window without any read back. [`Renderer::submit_on_gpu`] draws a frame and copies such a
//! rectangle in one submission and returns without waiting for it ([`InFlight`]).

use std::sync::Arc;

use ash::vk;

use super::super::commands::{begin_one_time, color_copy, submit, submit_and_wait, wait_and_reset};
use super::super::context::Context;
use super::super::error::RasterError;
use super::super::gpu_scene::GpuScene;
use super::super::readback;
use super::super::target::Target;
use super::Renderer;
use crate::image::Image;

/// The colour image of the renderer's last frame, in `TRANSFER_SRC_OPTIMAL` once its draw
/// (submitted earlier on the device's one queue, perhaps still running) is done.
pub(in crate::raster) struct DrawnColor {
    pub(in crate::raster) image: vk::Image,
    pub(in crate::raster) extent: vk::Extent2D,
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

/// A rectangle of the colour image: first column, first row, width and height.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Region {
    pub x: u32,
    pub y: u32,
    pub width: u32,
    pub height: u32,
}

impl Region {
    /// This rectangle clipped to an image of `extent`; `None` when nothing is left.
    fn clipped(self, extent: vk::Extent2D) -> Option<Region> {
        let x = self.x.min(extent.width);
        let y = self.y.min(extent.height);
        let width = self.width.min(extent.width - x);
        let height = self.height.min(extent.height - y);
        (width > 0 && height > 0).then_some(Region {
            x,
            y,
            width,
            height,
        })
    }
}

/// Records the copy of `region` (inside the image) of `target`'s colour to the start of its
/// readback buffer, made visible to the host.
///
/// # Safety
/// As [`record_whole`].
unsafe fn record_region(d: &ash::Device, cb: vk::CommandBuffer, target: &Target, r: Region) {
    let copy = color_copy(0, 0, 0, (r.width, r.height)).image_offset(vk::Offset3D {
        x: r.x as i32,
        y: r.y as i32,
        z: 0,
    });
    // SAFETY: the caller's contract.
    unsafe {
        d.cmd_copy_image_to_buffer(
            cb,
            target.readable[0].image,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            target.readback.buffer,
            &[copy],
        );
        record_to_host(d, cb, target.readback.buffer);
    }
}

/// A frame that [`Renderer::submit_on_gpu`] submitted and that may still be drawing: the
/// renderer and the scene stay borrowed until [`InFlight::finish`] (or the drop) waited for
/// it. Commands submitted on the device's queue meanwhile (the presenter's blit of this
/// frame) run after it.
pub struct InFlight<'a> {
    renderer: &'a mut Renderer,
    _scene: &'a GpuScene,
    region: Option<Region>,
    waited: bool,
}

impl InFlight<'_> {
    /// Waits for the frame; returns the rectangle asked for, read back (as
    /// [`Renderer::read_region`] reads it), or `None` when none was asked for or nothing of
    /// it lies inside the frame.
    pub fn finish(mut self) -> Result<Option<Image>, RasterError> {
        self.wait()?;
        let Some(r) = self.region else {
            return Ok(None);
        };
        self.renderer.decode_region(r).map(Some)
    }

    fn wait(&mut self) -> Result<(), RasterError> {
        if !self.waited {
            self.waited = true;
            // SAFETY: the fence was submitted by `submit_on_gpu` and not waited since.
            unsafe { wait_and_reset(&self.renderer.ctx.device, self.renderer.fence)? };
            self.renderer.check_validation()?;
        }
        Ok(())
    }
}

impl Drop for InFlight<'_> {
    fn drop(&mut self) {
        // The command buffer, the target and the scene's buffers are in use until then.
        let _ = self.wait();
    }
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
        let asked = Region {
            x,
            y,
            width,
            height,
        };
        let Some(r) = asked.clipped(extent) else {
            return Ok(Image {
                width: 0,
                height: 0,
                pixels: Vec::new(),
            });
        };
        // SAFETY: as `copy_now` records it; the rectangle lies inside the image.
        self.copy_now(|d, cb, target| unsafe { record_region(d, cb, target, r) })?;
        self.decode_region(r)
    }

    /// Draws one frame of `scene` (as [`Renderer::draw_on_gpu`], left on the GPU for a
    /// [`Presenter`](crate::raster::Presenter)) and, in the same submission, copies `region`
    /// of its colour (clipped to the frame) for the host, without waiting for either: the
    /// CPU goes on while the device draws, and [`InFlight::finish`] waits and returns the
    /// rectangle.
    pub fn submit_on_gpu<'a>(
        &'a mut self,
        scene: &'a GpuScene,
        region: Option<Region>,
    ) -> Result<InFlight<'a>, RasterError> {
        let extent = vk::Extent2D {
            width: scene.width,
            height: scene.height,
        };
        let region = region.and_then(|r| r.clipped(extent));
        self.record_frame(scene, |d, cb, target| {
            if let Some(r) = region {
                // SAFETY: `record_frame`'s contract for `then`; `r` lies inside the image.
                unsafe { record_region(d, cb, target, r) };
            }
        })?;
        // The readback buffer's start will hold the rectangle, not the frame.
        self.copied = false;
        // SAFETY: the command buffer is recording (above); queue and fence are this device's;
        // the InFlight waits for the fence before the renderer or the scene is used again.
        unsafe {
            submit(
                &self.ctx.device,
                self.ctx.queue,
                self.command_buffer,
                self.fence,
            )?
        };
        Ok(InFlight {
            renderer: self,
            _scene: scene,
            region,
            waited: false,
        })
    }

    /// The rectangle `r` that was just copied to the readback buffer's start, decoded.
    fn decode_region(&mut self, r: Region) -> Result<Image, RasterError> {
        // The buffer's start now holds the rectangle, not the frame.
        self.copied = false;
        let target = self.drawn_target()?;
        target.readback.sync_host(false)?;
        let bytes = r.width as usize * r.height as usize * target.color.bytes();
        let pixels = readback::pixels(&target.readback.mapped()?[..bytes], target.color);
        Ok(Image {
            width: r.width,
            height: r.height,
            pixels,
        })
    }

    /// The colour image of the last frame, for the presenter's blit.
    pub(in crate::raster) fn drawn_color(&self) -> Option<DrawnColor> {
        self.target.as_ref().map(|t| DrawnColor {
            image: t.readable[0].image,
            extent: t.extent,
        })
    }

    pub(in crate::raster) fn context(&self) -> &Arc<Context> {
        &self.ctx
    }
}
