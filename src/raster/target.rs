//! The offscreen render target: RGBA32F colour (multisampled with a resolve image when MSAA is
//! on), D32 depth, optional AOV attachments (eye position, normal), the render pass that
//! clears them and leaves the readable images in `TRANSFER_SRC_OPTIMAL`, and a host-visible
//! buffer they are copied to (the headless pattern: render, copy, map).

use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::budget::{DeviceLimits, TargetShape};
use super::context::Context;
use super::error::{RasterError, VkContext};
use super::format::{AOV_FORMAT, AOV_PIXEL_BYTES, ColorFormat};
use super::memory::{Buffer, Image2d};

pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// MSAA sample counts the device offers for both RGBA32F colour and D32 depth.
pub fn supported_samples(ctx: &Context) -> Vec<u32> {
    // SAFETY: a query on a live physical device.
    let limits = unsafe { ctx.instance.get_physical_device_properties(ctx.physical) }.limits;
    let both = limits.framebuffer_color_sample_counts & limits.framebuffer_depth_sample_counts;
    [1, 2, 4, 8, 16, 32, 64]
        .into_iter()
        .filter(|&n| both.contains(vk::SampleCountFlags::from_raw(n)))
        .collect()
}

pub(crate) struct Target {
    ctx: Arc<Context>,
    pub extent: vk::Extent2D,
    pub samples: vk::SampleCountFlags,
    pub aov: bool,
    pub color: ColorFormat,
    pub render_pass: vk::RenderPass,
    pub framebuffer: vk::Framebuffer,
    /// Images copied to `readback`, in order: colour, then the AOVs.
    pub readable: Vec<Image2d>,
    /// Multisampled colour and depth (depth is always here).
    _attachments: Vec<Image2d>,
    pub readback: Buffer,
}

impl Target {
    pub fn new(
        ctx: &Arc<Context>,
        width: u32,
        height: u32,
        msaa: u32,
        aov: bool,
        color_format: ColorFormat,
    ) -> Result<Self, RasterError> {
        // Refused before anything is created: Vulkan does not check an image side itself.
        TargetShape {
            width,
            height,
            msaa,
            aov,
            color: color_format,
        }
        .check(&DeviceLimits::query(ctx))?;
        let extent = vk::Extent2D { width, height };
        let samples = vk::SampleCountFlags::from_raw(msaa);
        let multisampled = msaa > 1;
        let read_usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
        let one = vk::SampleCountFlags::TYPE_1;
        let readable_count = if aov { 3 } else { 1 };
        let mut readable = Vec::new();
        let format_of = |k: usize| {
            if k == 0 {
                color_format.vk()
            } else {
                AOV_FORMAT
            }
        };
        for k in 0..readable_count {
            readable.push(Image2d::new(
                ctx,
                "readable",
                extent,
                format_of(k),
                one,
                read_usage,
            )?);
        }
        let mut attachments = Vec::new();
        if multisampled {
            attachments.push(Image2d::new(
                ctx,
                "msaa colour",
                extent,
                color_format.vk(),
                samples,
                vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSIENT_ATTACHMENT,
            )?);
        }
        attachments.push(Image2d::new(
            ctx,
            "depth",
            extent,
            DEPTH_FORMAT,
            samples,
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
        )?);

        // Attachment order: colour (msaa or readable), AOVs, depth, [resolve].
        let color = |format: vk::Format,
                     s: vk::SampleCountFlags,
                     final_layout: vk::ImageLayout,
                     store: bool| {
            vk::AttachmentDescription::default()
                .format(format)
                .samples(s)
                .load_op(vk::AttachmentLoadOp::CLEAR)
                .store_op(if store {
                    vk::AttachmentStoreOp::STORE
                } else {
                    vk::AttachmentStoreOp::DONT_CARE
                })
                .stencil_load_op(vk::AttachmentLoadOp::DONT_CARE)
                .stencil_store_op(vk::AttachmentStoreOp::DONT_CARE)
                .initial_layout(vk::ImageLayout::UNDEFINED)
                .final_layout(final_layout)
        };
        let src = vk::ImageLayout::TRANSFER_SRC_OPTIMAL;
        let att = vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL;
        let mut descs = vec![if multisampled {
            color(color_format.vk(), samples, att, false)
        } else {
            color(color_format.vk(), one, src, true)
        }];
        let mut views = vec![if multisampled {
            attachments[0].view
        } else {
            readable[0].view
        }];
        for img in readable.iter().skip(1) {
            descs.push(color(AOV_FORMAT, one, src, true));
            views.push(img.view);
        }
        let depth_index = descs.len() as u32;
        descs.push(
            vk::AttachmentDescription::default()
                .format(DEPTH_FORMAT)
                .samples(samples)
                .load_op(vk::AttachmentLoadOp::CLEAR)
                .store_op(vk::AttachmentStoreOp::DONT_CARE)
                .stencil_load_op(vk::AttachmentLoadOp::DONT_CARE)
                .stencil_store_op(vk::AttachmentStoreOp::DONT_CARE)
                .initial_layout(vk::ImageLayout::UNDEFINED)
                .final_layout(vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL),
        );
        views.push(attachments.last().expect("depth").view);
        let color_refs: Vec<_> = (0..readable_count as u32)
            .map(|i| vk::AttachmentReference {
                attachment: i,
                layout: att,
            })
            .collect();
        let depth_ref = vk::AttachmentReference {
            attachment: depth_index,
            layout: vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
        };
        let resolve_refs = [vk::AttachmentReference {
            attachment: depth_index + 1,
            layout: att,
        }];
        if multisampled {
            descs.push(
                color(color_format.vk(), one, src, true).load_op(vk::AttachmentLoadOp::DONT_CARE),
            );
            views.push(readable[0].view);
        }
        let mut subpass = vk::SubpassDescription::default()
            .pipeline_bind_point(vk::PipelineBindPoint::GRAPHICS)
            .color_attachments(&color_refs)
            .depth_stencil_attachment(&depth_ref);
        if multisampled {
            subpass = subpass.resolve_attachments(&resolve_refs);
        }
        let dependencies = [
            vk::SubpassDependency::default()
                .src_subpass(vk::SUBPASS_EXTERNAL)
                .dst_subpass(0)
                .src_stage_mask(vk::PipelineStageFlags::TRANSFER)
                .src_access_mask(vk::AccessFlags::TRANSFER_READ)
                .dst_stage_mask(
                    vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT
                        | vk::PipelineStageFlags::EARLY_FRAGMENT_TESTS,
                )
                .dst_access_mask(
                    vk::AccessFlags::COLOR_ATTACHMENT_WRITE
                        | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_WRITE,
                ),
            vk::SubpassDependency::default()
                .src_subpass(0)
                .dst_subpass(vk::SUBPASS_EXTERNAL)
                .src_stage_mask(vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT)
                .src_access_mask(vk::AccessFlags::COLOR_ATTACHMENT_WRITE)
                .dst_stage_mask(vk::PipelineStageFlags::TRANSFER)
                .dst_access_mask(vk::AccessFlags::TRANSFER_READ),
        ];
        let subpasses = [subpass];
        let info = vk::RenderPassCreateInfo::default()
            .attachments(&descs)
            .subpasses(&subpasses)
            .dependencies(&dependencies);
        let readback = Buffer::new(
            ctx,
            "readback",
            width as u64
                * height as u64
                * (color_format.bytes() as u64 + (readable_count as u64 - 1) * AOV_PIXEL_BYTES),
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
        )?;
        let mut this = Self {
            ctx: ctx.clone(),
            extent,
            samples,
            aov,
            color: color_format,
            render_pass: vk::RenderPass::null(),
            framebuffer: vk::Framebuffer::null(),
            readable,
            _attachments: attachments,
            readback,
        };
        // SAFETY: valid create infos; `this` destroys what exists if a step fails.
        this.render_pass =
            unsafe { ctx.device.create_render_pass(&info, None) }.call("vkCreateRenderPass")?;
        let fb_info = vk::FramebufferCreateInfo::default()
            .render_pass(this.render_pass)
            .attachments(&views)
            .width(width)
            .height(height)
            .layers(1);
        this.framebuffer =
            unsafe { ctx.device.create_framebuffer(&fb_info, None) }.call("vkCreateFramebuffer")?;
        Ok(this)
    }

    pub fn matches(
        &self,
        width: u32,
        height: u32,
        msaa: u32,
        aov: bool,
        color: ColorFormat,
    ) -> bool {
        self.extent.width == width
            && self.extent.height == height
            && self.samples.as_raw() == msaa
            && self.aov == aov
            && self.color == color
    }

    /// Byte offset of readable image `k` (colour first, then the AOVs) in `readback`.
    pub fn layer_offset(&self, k: usize) -> u64 {
        let pixels = self.extent.width as u64 * self.extent.height as u64;
        if k == 0 {
            0
        } else {
            pixels * (self.color.bytes() as u64 + (k as u64 - 1) * AOV_PIXEL_BYTES)
        }
    }

    /// Clear values in attachment order: background, AOV "no surface" markers, depth 1.
    pub fn clear_values(&self, background: [f32; 4]) -> Vec<vk::ClearValue> {
        let mut v = vec![vk::ClearValue {
            color: vk::ClearColorValue {
                float32: background,
            },
        }];
        if self.aov {
            // w = -1 marks pixels no surface covered (facing flag / object index otherwise).
            for _ in 0..2 {
                v.push(vk::ClearValue {
                    color: vk::ClearColorValue {
                        float32: [0.0, 0.0, 0.0, -1.0],
                    },
                });
            }
        }
        v.push(vk::ClearValue {
            depth_stencil: vk::ClearDepthStencilValue {
                depth: 1.0,
                stencil: 0,
            },
        });
        if self.samples != vk::SampleCountFlags::TYPE_1 {
            v.push(vk::ClearValue::default());
        }
        v
    }
}

impl Drop for Target {
    fn drop(&mut self) {
        // SAFETY: idle when dropped; the images go after (their own Drop).
        unsafe {
            self.ctx.device.destroy_framebuffer(self.framebuffer, None);
            self.ctx.device.destroy_render_pass(self.render_pass, None);
        }
    }
}
