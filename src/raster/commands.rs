//! The command-buffer steps every submission here shares: begin a one-time recording, move a
//! colour image from one use to the next (layout, access and stage together), the region of a
//! buffer ↔ image copy, and submit on a fence, waiting for it at once or later. The renderer's frames, texture uploads
//! and the viewer's presentation record through these, so a barrier is spelled one way.

use ash::vk;

use super::error::{RasterError, VkContext};

/// How an image is used at one point of a command buffer: its layout, the accesses that use
/// it and the pipeline stage they happen in.
#[derive(Debug, Clone, Copy)]
pub(super) struct ImageUse {
    pub layout: vk::ImageLayout,
    pub access: vk::AccessFlags,
    pub stage: vk::PipelineStageFlags,
}

impl ImageUse {
    /// Contents not needed (a fresh image, or one about to be overwritten whole).
    pub const DISCARD: Self = Self::new(
        vk::ImageLayout::UNDEFINED,
        vk::AccessFlags::empty(),
        vk::PipelineStageFlags::TOP_OF_PIPE,
    );
    pub const TRANSFER_DST: Self = Self::new(
        vk::ImageLayout::TRANSFER_DST_OPTIMAL,
        vk::AccessFlags::TRANSFER_WRITE,
        vk::PipelineStageFlags::TRANSFER,
    );
    pub const TRANSFER_SRC: Self = Self::new(
        vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
        vk::AccessFlags::TRANSFER_READ,
        vk::PipelineStageFlags::TRANSFER,
    );
    pub const COLOR_ATTACHMENT: Self = Self::new(
        vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
        vk::AccessFlags::COLOR_ATTACHMENT_WRITE,
        vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT,
    );
    pub const FRAGMENT_SAMPLED: Self = Self::new(
        vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
        vk::AccessFlags::SHADER_READ,
        vk::PipelineStageFlags::FRAGMENT_SHADER,
    );
    /// Handed to the presentation engine (which needs no access mask).
    pub const PRESENT: Self = Self::new(
        vk::ImageLayout::PRESENT_SRC_KHR,
        vk::AccessFlags::empty(),
        vk::PipelineStageFlags::BOTTOM_OF_PIPE,
    );

    const fn new(
        layout: vk::ImageLayout,
        access: vk::AccessFlags,
        stage: vk::PipelineStageFlags,
    ) -> Self {
        Self {
            layout,
            access,
            stage,
        }
    }
}

/// The colour aspect of an image's first `levels` mip levels, one layer.
pub(super) fn color_range(levels: u32) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange::default()
        .aspect_mask(vk::ImageAspectFlags::COLOR)
        .level_count(levels)
        .layer_count(1)
}

/// A tightly packed copy between a buffer at `offset` and mip `level` of a colour image,
/// `width` × `height` texels, rows `row_length` texels apart in the buffer (0: `width`).
pub(super) fn color_copy(
    offset: u64,
    level: u32,
    row_length: u32,
    (width, height): (u32, u32),
) -> vk::BufferImageCopy {
    vk::BufferImageCopy::default()
        .buffer_offset(offset)
        .buffer_row_length(row_length)
        .image_subresource(
            vk::ImageSubresourceLayers::default()
                .aspect_mask(vk::ImageAspectFlags::COLOR)
                .mip_level(level)
                .layer_count(1),
        )
        .image_extent(vk::Extent3D {
            width,
            height,
            depth: 1,
        })
}

/// Resets `cb` and begins a one-time-submit recording.
///
/// # Safety
/// `cb` belongs to `d`, comes from a pool that allows resetting it, and is not pending.
pub(super) unsafe fn begin_one_time(
    d: &ash::Device,
    cb: vk::CommandBuffer,
) -> Result<(), RasterError> {
    // SAFETY: the caller's contract.
    unsafe {
        d.reset_command_buffer(cb, vk::CommandBufferResetFlags::empty())
            .call("vkResetCommandBuffer")?;
        d.begin_command_buffer(
            cb,
            &vk::CommandBufferBeginInfo::default()
                .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT),
        )
        .call("vkBeginCommandBuffer")
    }
}

/// Records the barrier that moves `range` of `image` from use `from` to use `to`.
///
/// # Safety
/// `cb` is recording, and `image` belongs to `d` and lives until the commands complete.
pub(super) unsafe fn transition(
    d: &ash::Device,
    cb: vk::CommandBuffer,
    image: vk::Image,
    range: vk::ImageSubresourceRange,
    from: ImageUse,
    to: ImageUse,
) {
    let barrier = vk::ImageMemoryBarrier::default()
        .old_layout(from.layout)
        .new_layout(to.layout)
        .src_access_mask(from.access)
        .dst_access_mask(to.access)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .image(image)
        .subresource_range(range);
    // SAFETY: the caller's contract.
    unsafe {
        d.cmd_pipeline_barrier(
            cb,
            from.stage,
            to.stage,
            vk::DependencyFlags::empty(),
            &[],
            &[],
            &[barrier],
        );
    }
}

/// Ends `cb`, submits it alone on `queue` and waits for `fence` (unsignalled on entry,
/// unsignalled again on return, also when the wait fails).
///
/// # Safety
/// `cb` is recording on `d`; `queue` and `fence` belong to `d`.
pub(super) unsafe fn submit_and_wait(
    d: &ash::Device,
    queue: vk::Queue,
    cb: vk::CommandBuffer,
    fence: vk::Fence,
) -> Result<(), RasterError> {
    // SAFETY: the caller's contract.
    unsafe {
        submit(d, queue, cb, fence)?;
        wait_and_reset(d, fence)
    }
}

/// Ends `cb` and submits it alone on `queue`, signalling `fence` (unsignalled on entry) when
/// it completes; returns without waiting (see [`wait_and_reset`]).
///
/// # Safety
/// `cb` is recording on `d`; `queue` and `fence` belong to `d`.
pub(super) unsafe fn submit(
    d: &ash::Device,
    queue: vk::Queue,
    cb: vk::CommandBuffer,
    fence: vk::Fence,
) -> Result<(), RasterError> {
    // SAFETY: the caller's contract.
    unsafe {
        d.end_command_buffer(cb).call("vkEndCommandBuffer")?;
        let cbs = [cb];
        d.queue_submit(
            queue,
            &[vk::SubmitInfo::default().command_buffers(&cbs)],
            fence,
        )
        .call("vkQueueSubmit")
    }
}

/// Waits for `fence` of a [`submit`] and unsignals it again (also when the wait fails).
///
/// # Safety
/// `fence` belongs to `d` and was submitted.
pub(super) unsafe fn wait_and_reset(d: &ash::Device, fence: vk::Fence) -> Result<(), RasterError> {
    // SAFETY: the caller's contract.
    unsafe {
        let waited = d.wait_for_fences(&[fence], true, u64::MAX);
        d.reset_fences(&[fence]).call("vkResetFences")?;
        waited.call("vkWaitForFences")
    }
}
