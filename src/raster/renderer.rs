//! The reusable renderer: one Vulkan context, cached pipelines and render target, a command
//! buffer and a fence. Upload a scene once ([`Renderer::upload`]), then draw it as often as
//! wanted ([`Renderer::draw`]) and read the result back ([`Renderer::read_back`]).

use std::sync::Arc;

use ash::vk;
use raw_window_handle::RawDisplayHandle;

use super::commands::{begin_one_time, submit_and_wait};
use super::context::{Context, DeviceInfo};
use super::error::{RasterError, VkContext};
use super::gpu_scene::{GpuScene, LIGHT_FLOATS};
use super::mesh_cache::MeshCache;
use super::pipeline::{PUSH_CONSTANT_BYTES, Pipelines};
use super::readback;
use super::target::{self, Target};
use super::texture::TextureCache;
use super::{LocalRender, LocalStats, RasterOptions};
use crate::image::Rendered;

#[path = "frame_copy.rs"]
mod frame_copy;
#[path = "upload.rs"]
mod upload;

pub use frame_copy::{InFlight, Region};

pub struct Renderer {
    opts: RasterOptions,
    command_pool: vk::CommandPool,
    command_buffer: vk::CommandBuffer,
    fence: vk::Fence,
    target: Option<Target>,
    /// The readback buffer holds the target's last frame (see [`Renderer::draw_on_gpu`]).
    copied: bool,
    pipelines: Pipelines,
    /// What uploads keep of each mesh for the next (see [`MeshCache`]).
    meshes: MeshCache,
    /// The textures the last upload bound, for the next one.
    textures: TextureCache,
    ctx: Arc<Context>,
}

impl Renderer {
    pub fn new(opts: &RasterOptions) -> Result<Self, RasterError> {
        let opts = checked(opts)?;
        let ctx = Context::new(opts.device.as_deref(), opts.validation, None)?;
        Self::on_context(Arc::new(ctx), opts)
    }

    /// A renderer whose device can also present to windows of `display`: the viewer's
    /// [`Presenter`](super::Presenter) shares it and shows its frames without reading them
    /// back.
    pub fn for_window(
        opts: &RasterOptions,
        display: RawDisplayHandle,
    ) -> Result<Self, RasterError> {
        let opts = checked(opts)?;
        let ctx = Context::new(opts.device.as_deref(), opts.validation, Some(display))?;
        Self::on_context(Arc::new(ctx), opts)
    }

    /// A renderer with other options on this one's device (`opts.device` and
    /// `opts.validation` are this one's): a presenter made for this renderer shows its frames
    /// too.
    pub fn with_options(&self, opts: &RasterOptions) -> Result<Self, RasterError> {
        let opts = RasterOptions {
            device: self.opts.device.clone(),
            validation: self.opts.validation,
            ..checked(opts)?
        };
        Self::on_context(self.ctx.clone(), opts)
    }

    fn on_context(ctx: Arc<Context>, opts: RasterOptions) -> Result<Self, RasterError> {
        let supported = target::supported_samples(&ctx);
        if !supported.contains(&opts.msaa) {
            return Err(RasterError::Msaa {
                requested: opts.msaa,
                supported,
                device: ctx.info.name.clone(),
            });
        }
        let pipelines = Pipelines::new(&ctx)?;
        let d = &ctx.device;
        // SAFETY: valid create infos on a live device; destroyed in Drop.
        let command_pool = unsafe {
            d.create_command_pool(
                &vk::CommandPoolCreateInfo::default()
                    .queue_family_index(ctx.queue_family)
                    .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER),
                None,
            )
        }
        .call("vkCreateCommandPool")?;
        let mut this = Self {
            opts,
            command_pool,
            command_buffer: vk::CommandBuffer::null(),
            fence: vk::Fence::null(),
            target: None,
            copied: false,
            pipelines,
            meshes: MeshCache::default(),
            textures: TextureCache::default(),
            ctx: ctx.clone(),
        };
        this.command_buffer = unsafe {
            d.allocate_command_buffers(
                &vk::CommandBufferAllocateInfo::default()
                    .command_pool(command_pool)
                    .level(vk::CommandBufferLevel::PRIMARY)
                    .command_buffer_count(1),
            )
        }
        .call("vkAllocateCommandBuffers")?[0];
        this.fence = unsafe { d.create_fence(&vk::FenceCreateInfo::default(), None) }
            .call("vkCreateFence")?;
        Ok(this)
    }

    pub fn device(&self) -> &DeviceInfo {
        &self.ctx.info
    }

    /// True when the Khronos validation layer is on (its messages fail every frame).
    pub fn validating(&self) -> bool {
        self.ctx.validating()
    }

    /// Pipelines created so far (one per shader variant and sample count in use).
    pub fn pipeline_count(&self) -> usize {
        self.pipelines.len()
    }

    /// Meshes whose checks, vertex order and buffers the next upload can reuse: those of the
    /// last scene uploaded.
    pub fn cached_meshes(&self) -> usize {
        self.meshes.len()
    }

    /// Textures the next upload can bind without copying them again: those of the last scene
    /// uploaded.
    pub fn cached_textures(&self) -> usize {
        self.textures.len()
    }

    pub fn options(&self) -> &RasterOptions {
        &self.opts
    }

    fn check_validation(&self) -> Result<(), RasterError> {
        let messages = self.ctx.take_messages();
        if messages.is_empty() {
            Ok(())
        } else {
            Err(RasterError::Validation(messages))
        }
    }

    /// Draws one frame of `scene` and copies it into the host-visible readback buffer; returns
    /// when the GPU is done.
    pub fn draw(&mut self, scene: &GpuScene) -> Result<(), RasterError> {
        self.draw_frame(scene, true)
    }

    /// Draws one frame of `scene` and leaves it on the GPU, for a
    /// [`Presenter`](super::Presenter) to show; returns when the GPU is done.
    /// [`Renderer::copy_back`] or [`Renderer::read_region`] bring it to the host.
    pub fn draw_on_gpu(&mut self, scene: &GpuScene) -> Result<(), RasterError> {
        self.draw_frame(scene, false)
    }

    fn draw_frame(&mut self, scene: &GpuScene, copy: bool) -> Result<(), RasterError> {
        self.record_frame(scene, |d, cb, target| {
            if copy {
                // SAFETY: `record_frame`'s contract for `then`.
                unsafe { frame_copy::record_whole(d, cb, target) };
            }
        })?;
        // SAFETY: the command buffer is recording (above); queue and fence are this device's.
        unsafe {
            submit_and_wait(
                &self.ctx.device,
                self.ctx.queue,
                self.command_buffer,
                self.fence,
            )?
        };
        self.copied = copy;
        self.check_validation()
    }

    /// Begins the command buffer and records one frame of `scene` into the target (made
    /// anew when its size changed), then `then` (called with the device, the command buffer
    /// recording outside a render pass, and the target, whose images are in
    /// `TRANSFER_SRC_OPTIMAL`); the caller ends and submits it.
    fn record_frame(
        &mut self,
        scene: &GpuScene,
        then: impl FnOnce(&ash::Device, vk::CommandBuffer, &Target),
    ) -> Result<(), RasterError> {
        if !Arc::ptr_eq(&scene.ctx, &self.ctx) {
            return Err(RasterError::Option(
                "a GpuScene can only be drawn by the Renderer that uploaded it".into(),
            ));
        }
        let (w, h, msaa, aov) = (scene.width, scene.height, self.opts.msaa, self.opts.aovs);
        // Samples, AOVs and format are fixed per renderer, so every target it makes has a
        // compatible render pass and the cached pipelines stay valid; only the size changes.
        let format = self.opts.color_format;
        if !self
            .target
            .as_ref()
            .is_some_and(|t| t.matches(w, h, msaa, aov, format))
        {
            if self.target.is_some() {
                // A presenter's blit of the last frame may still read the old image.
                // SAFETY: a plain wait on a live device.
                unsafe { self.ctx.device.device_wait_idle() }.call("vkDeviceWaitIdle")?;
            }
            self.target = None;
            self.target = Some(Target::new(&self.ctx, w, h, msaa, aov, format)?);
        }
        let target = self.target.as_ref().expect("just created");
        let (render_pass, samples) = (target.render_pass, target.samples);
        let mut pipelines = Vec::with_capacity(scene.objects.len());
        for o in &scene.objects {
            pipelines.push(
                self.pipelines
                    .get(o.variant, o.culling, render_pass, samples)?,
            );
        }
        let target = self.target.as_ref().expect("just created");
        let d = &self.ctx.device;
        let cb = self.command_buffer;
        // SAFETY: the command buffer is idle (every submit waits on the fence); all handles
        // recorded belong to this device and outlive the submission.
        unsafe {
            begin_one_time(d, cb)?;
            let clamp = self.opts.clamp;
            if let Some(pass) = &scene.prelit {
                // The pass's uniform block holds the object's lights from row 0.
                pass.record(cb, &mut self.pipelines, |i| {
                    push_constants(scene, i, clamp, 0, scene.objects[i].light_count)
                })?;
            }
            let clears = target.clear_values(scene.background);
            let area = vk::Rect2D {
                offset: vk::Offset2D::default(),
                extent: target.extent,
            };
            d.cmd_begin_render_pass(
                cb,
                &vk::RenderPassBeginInfo::default()
                    .render_pass(target.render_pass)
                    .framebuffer(target.framebuffer)
                    .render_area(area)
                    .clear_values(&clears),
                vk::SubpassContents::INLINE,
            );
            d.cmd_set_viewport(
                cb,
                0,
                &[vk::Viewport {
                    x: 0.0,
                    y: 0.0,
                    width: w as f32,
                    height: h as f32,
                    min_depth: 0.0,
                    max_depth: 1.0,
                }],
            );
            d.cmd_set_scissor(cb, 0, &[area]);
            // Set 0's dynamic offset places the UNIFORM_LIGHTS window at a draw's run (the
            // runs start at multiples of 768 bytes, see light_reach::RUN_ALIGN_ROWS).
            let bind_scene_set = |first_light: u32| {
                d.cmd_bind_descriptor_sets(
                    cb,
                    vk::PipelineBindPoint::GRAPHICS,
                    self.pipelines.layout,
                    0,
                    &[scene.descriptor_set],
                    &[first_light * LIGHT_FLOATS as u32 * 4],
                )
            };
            bind_scene_set(0);
            let mut bound = vk::Pipeline::null();
            for (i, (o, &p)) in scene.objects.iter().zip(&pipelines).enumerate() {
                if o.index_count == 0 {
                    continue;
                }
                if p != bound {
                    d.cmd_bind_pipeline(cb, vk::PipelineBindPoint::GRAPHICS, p);
                    bound = p;
                }
                for (first, bound) in [(1, &o.texture), (2, &o.opacity)] {
                    if let Some((_, set)) = bound {
                        d.cmd_bind_descriptor_sets(
                            cb,
                            vk::PipelineBindPoint::GRAPHICS,
                            self.pipelines.layout,
                            first,
                            &[*set],
                            &[],
                        );
                    }
                }
                d.cmd_bind_vertex_buffers(cb, 0, &[o.mesh.vertices.buffer], &[0]);
                d.cmd_bind_index_buffer(cb, o.mesh.indices.buffer, 0, vk::IndexType::UINT32);
                for draw in &o.draws {
                    if o.variant.uniform_lights() {
                        bind_scene_set(draw.first_light);
                    }
                    d.cmd_push_constants(
                        cb,
                        self.pipelines.layout,
                        vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
                        0,
                        &push_constants(scene, i, clamp, draw.first_light, draw.light_count),
                    );
                    d.cmd_draw_indexed(cb, draw.index_count, 1, draw.first_index, 0, 0);
                }
            }
            d.cmd_end_render_pass(cb);
        }
        then(d, cb, target);
        Ok(())
    }

    /// The last frame drawn, as an [`Image`](crate::image::Image) (row 0 at the top) plus the
    /// AOV layers when they were asked for. After [`Renderer::draw_on_gpu`], call
    /// [`Renderer::copy_back`] first.
    pub fn read_back(&self, scene: &GpuScene) -> Result<Rendered, RasterError> {
        let target = self
            .target
            .as_ref()
            .filter(|_| self.copied)
            .ok_or_else(|| {
                RasterError::Option("read_back before draw (or copy_back after draw_on_gpu)".into())
            })?;
        target.readback.sync_host(false)?;
        readback::decode(target.readback.mapped()?, scene, target)
    }

    /// Draws and reads back one frame, shaped as [`render`](super::render)'s result; its
    /// `stats.time` is this frame's draw and read-back (the upload is [`Renderer::upload`]'s).
    pub fn render(&mut self, scene: &GpuScene) -> Result<LocalRender, RasterError> {
        let start = std::time::Instant::now();
        self.draw(scene)?;
        let rendered = self.read_back(scene)?;
        Ok(LocalRender {
            rendered,
            stats: LocalStats {
                device: self.device().name.clone(),
                triangles: scene.triangle_count(),
                time: start.elapsed(),
            },
        })
    }
}

/// Object `i`'s push constants (`pc` in shaders/include/lighting.glsl) for a draw or its
/// compute lighting pass lit by `light_count` lights from row `first_light` on.
fn push_constants(
    scene: &GpuScene,
    i: usize,
    clamp: bool,
    first_light: u32,
    light_count: u32,
) -> Vec<u8> {
    let o = &scene.objects[i];
    let mut push = Vec::with_capacity(PUSH_CONSTANT_BYTES as usize);
    for x in scene.global_ambient {
        push.extend(x.to_ne_bytes());
    }
    for x in [i as u32, light_count, clamp as u32, o.texture_env] {
        push.extend(x.to_ne_bytes());
    }
    push.extend(o.alpha_cutoff.to_ne_bytes());
    push.extend(scene.color_material.to_ne_bytes());
    push.extend(first_light.to_ne_bytes());
    push
}

/// `opts` with its colour format resolved, or the reason it cannot render.
fn checked(opts: &RasterOptions) -> Result<RasterOptions, RasterError> {
    if ![1, 2, 4, 8, 16].contains(&opts.msaa) {
        return Err(RasterError::Option(format!(
            "--msaa {}: use 1, 4 or 8",
            opts.msaa
        )));
    }
    if opts.clamp_required() && !opts.clamp {
        return Err(RasterError::Option(format!(
            "colour format {:?} holds only [0, 1]: HDR (--hdr) needs rgba32f",
            opts.color_format
        )));
    }
    if opts.aovs && opts.msaa > 1 {
        return Err(RasterError::Option(
            "AOVs need --msaa 1 (averaged positions and normals are meaningless)".into(),
        ));
    }
    Ok(RasterOptions {
        color_format: opts.color_format.resolve(opts.clamp),
        ..opts.clone()
    })
}

impl Drop for Renderer {
    fn drop(&mut self) {
        // SAFETY: wait for the GPU, then destroy in reverse creation order; the target and
        // pipelines (fields) follow, and the context goes with its last Arc.
        unsafe {
            let d = &self.ctx.device;
            let _ = d.device_wait_idle();
            d.destroy_fence(self.fence, None);
            d.destroy_command_pool(self.command_pool, None);
        }
        self.target = None;
    }
}
