//! The viewer's editing panel on screen: egui's triangles, drawn by `egui-ash-renderer` into
//! the swapchain image over the frame the [`Presenter`](super::Presenter) blitted and copied
//! there.
//!
//! One render pass loads that frame (`LOAD_OP_LOAD`, from `TRANSFER_DST_OPTIMAL`) and
//! leaves the image in `COLOR_ATTACHMENT_OPTIMAL`, from where the presenter moves it on (to be
//! read back for a capture, or presented). The swapchain images
//! are UNORM and egui's colours are sRGB-encoded: the renderer is told the framebuffer is not
//! sRGB, so it writes encoded values, as egui looks everywhere else.

use ash::vk;
use egui_ash_renderer::{Options, RenderMode, Renderer, allocator::DefaultAllocator};

use super::error::{RasterError, VkContext};

/// What egui painted for one frame: its meshes and the texture changes they need.
pub struct UiFrame {
    pub primitives: Vec<egui::ClippedPrimitive>,
    pub textures: egui::TexturesDelta,
    pub pixels_per_point: f32,
}

fn ui_error(e: egui_ash_renderer::RendererError) -> RasterError {
    RasterError::Option(format!("drawing the editing panel: {e}"))
}

/// The egui renderer and the render pass and framebuffers it draws through.
pub(super) struct Overlay {
    renderer: Renderer<DefaultAllocator>,
    render_pass: vk::RenderPass,
    format: vk::Format,
    views: Vec<vk::ImageView>,
    framebuffers: Vec<vk::Framebuffer>,
    /// egui's frees, applied once the frame that last used them has finished.
    to_free: Vec<egui::TextureId>,
    device: ash::Device,
}

impl Overlay {
    pub(super) fn new(
        instance: &ash::Instance,
        physical: vk::PhysicalDevice,
        device: &ash::Device,
        format: vk::Format,
    ) -> Result<Overlay, RasterError> {
        let render_pass = create_render_pass(device, format)?;
        let renderer = Renderer::with_default_allocator(
            instance,
            physical,
            device.clone(),
            RenderMode::RenderPass(render_pass),
            Options {
                in_flight_frames: 1,
                srgb_framebuffer: false,
                ..Options::default()
            },
        );
        let renderer = match renderer {
            Ok(r) => r,
            Err(e) => {
                // SAFETY: nothing uses the render pass yet.
                unsafe { device.destroy_render_pass(render_pass, None) };
                return Err(ui_error(e));
            }
        };
        Ok(Overlay {
            renderer,
            render_pass,
            format,
            views: Vec::new(),
            framebuffers: Vec::new(),
            to_free: Vec::new(),
            device: device.clone(),
        })
    }

    /// Whether this overlay draws into swapchain images of `format`.
    pub(super) fn fits(&self, format: vk::Format) -> bool {
        self.format == format
    }

    /// The swapchain was (re)created: views and framebuffers for its images. The device must
    /// be idle.
    pub(super) fn set_images(
        &mut self,
        images: &[vk::Image],
        extent: vk::Extent2D,
    ) -> Result<(), RasterError> {
        self.destroy_framebuffers();
        let d = &self.device;
        for &image in images {
            let view_info = vk::ImageViewCreateInfo::default()
                .image(image)
                .view_type(vk::ImageViewType::TYPE_2D)
                .format(self.format)
                .subresource_range(
                    vk::ImageSubresourceRange::default()
                        .aspect_mask(vk::ImageAspectFlags::COLOR)
                        .level_count(1)
                        .layer_count(1),
                );
            // SAFETY: a valid create info for a live swapchain image of this device.
            let view = unsafe { d.create_image_view(&view_info, None) }
                .call("vkCreateImageView (panel)")?;
            self.views.push(view);
            let attachments = [view];
            let fb_info = vk::FramebufferCreateInfo::default()
                .render_pass(self.render_pass)
                .attachments(&attachments)
                .width(extent.width)
                .height(extent.height)
                .layers(1);
            // SAFETY: as above; the view was just made for this render pass's format.
            let fb = unsafe { d.create_framebuffer(&fb_info, None) }
                .call("vkCreateFramebuffer (panel)")?;
            self.framebuffers.push(fb);
        }
        Ok(())
    }

    /// Uploads egui's new textures (before recording: it submits its own copies) and frees
    /// those the previous frame released (its fence was waited on).
    pub(super) fn prepare(
        &mut self,
        queue: vk::Queue,
        pool: vk::CommandPool,
        ui: &mut UiFrame,
    ) -> Result<(), RasterError> {
        for id in self.to_free.drain(..) {
            self.renderer.free_texture(id).map_err(ui_error)?;
        }
        // Drained: egui insists that every delta is handled.
        for (id, deltas) in ui.textures.set.drain() {
            for delta in deltas {
                self.renderer
                    .set_texture(queue, pool, id, &delta)
                    .map_err(ui_error)?;
            }
        }
        self.to_free.extend(ui.textures.free.drain());
        Ok(())
    }

    /// Records the panel's render pass over swapchain image `index`, whose layout is
    /// `TRANSFER_DST_OPTIMAL` with the frame copied in.
    pub(super) fn record(
        &mut self,
        cb: vk::CommandBuffer,
        index: usize,
        extent: vk::Extent2D,
        ui: &UiFrame,
    ) -> Result<(), RasterError> {
        let begin = vk::RenderPassBeginInfo::default()
            .render_pass(self.render_pass)
            .framebuffer(self.framebuffers[index])
            .render_area(vk::Rect2D {
                offset: vk::Offset2D::default(),
                extent,
            });
        // SAFETY: `cb` is recording outside a render pass; the framebuffer is live.
        unsafe {
            self.device
                .cmd_begin_render_pass(cb, &begin, vk::SubpassContents::INLINE)
        };
        let drawn = self
            .renderer
            .cmd_draw(cb, extent, ui.pixels_per_point, &ui.primitives)
            .map_err(ui_error);
        // SAFETY: the render pass begun above.
        unsafe { self.device.cmd_end_render_pass(cb) };
        drawn
    }

    fn destroy_framebuffers(&mut self) {
        // SAFETY: callers make sure the device is idle.
        unsafe {
            for fb in self.framebuffers.drain(..) {
                self.device.destroy_framebuffer(fb, None);
            }
            for v in self.views.drain(..) {
                self.device.destroy_image_view(v, None);
            }
        }
    }
}

impl Drop for Overlay {
    fn drop(&mut self) {
        // SAFETY: the presenter waits for the device before dropping the overlay; the egui
        // renderer (a field) drops after this, destroying its own objects.
        self.destroy_framebuffers();
        unsafe { self.device.destroy_render_pass(self.render_pass, None) };
    }
}

fn create_render_pass(
    device: &ash::Device,
    format: vk::Format,
) -> Result<vk::RenderPass, RasterError> {
    let attachments = [vk::AttachmentDescription::default()
        .format(format)
        .samples(vk::SampleCountFlags::TYPE_1)
        .load_op(vk::AttachmentLoadOp::LOAD)
        .store_op(vk::AttachmentStoreOp::STORE)
        .stencil_load_op(vk::AttachmentLoadOp::DONT_CARE)
        .stencil_store_op(vk::AttachmentStoreOp::DONT_CARE)
        .initial_layout(vk::ImageLayout::TRANSFER_DST_OPTIMAL)
        .final_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)];
    let colour = [vk::AttachmentReference::default()
        .attachment(0)
        .layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)];
    let subpasses = [vk::SubpassDescription::default()
        .pipeline_bind_point(vk::PipelineBindPoint::GRAPHICS)
        .color_attachments(&colour)];
    // The frame's copy into the image comes before the panel's blending reads it; the
    // presenter's barrier after the pass orders what follows.
    let dependencies = [vk::SubpassDependency::default()
        .src_subpass(vk::SUBPASS_EXTERNAL)
        .dst_subpass(0)
        .src_stage_mask(vk::PipelineStageFlags::TRANSFER)
        .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
        .dst_stage_mask(vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT)
        .dst_access_mask(
            vk::AccessFlags::COLOR_ATTACHMENT_READ | vk::AccessFlags::COLOR_ATTACHMENT_WRITE,
        )];
    let info = vk::RenderPassCreateInfo::default()
        .attachments(&attachments)
        .subpasses(&subpasses)
        .dependencies(&dependencies);
    // SAFETY: a valid create info; the caller destroys the render pass.
    unsafe { device.create_render_pass(&info, None) }.call("vkCreateRenderPass (panel)")
}
