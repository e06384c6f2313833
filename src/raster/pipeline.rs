//! Graphics pipelines, one per shader variant and render-target shape, created on first use
//! and cached; the descriptor set layouts (set 0: lights, objects, the colours the compute
//! pass lit; set 1: a textured object's texture, set 2: its opacity texture, see
//! `texture.rs`) and push constants they share. Also the compute pipelines of the PRELIT
//! variants (`prelit.rs`), with a set of their own per object.

use std::collections::HashMap;
use std::io::Cursor;
use std::sync::Arc;

use ash::vk;

use super::context::Context;
use super::cull_state::Culling;
use super::error::{RasterError, VkContext};
use super::variant::Variant;

/// Push constants: `vec4 global_ambient; uint object_index; uint light_count; uint clamp;
/// uint texture_env; float alpha_cutoff; uint color_material; uint first_light`.
pub const PUSH_CONSTANT_BYTES: u32 = 44;

pub(crate) struct Pipelines {
    ctx: Arc<Context>,
    pub set_layout: vk::DescriptorSetLayout,
    pub texture_set_layout: vk::DescriptorSetLayout,
    pub layout: vk::PipelineLayout,
    /// The compute pass's one set: the object's lights and its `Object` (uniform buffers),
    /// the lit colours and its vertex words (storage buffers).
    pub compute_set_layout: vk::DescriptorSetLayout,
    pub compute_layout: vk::PipelineLayout,
    cache: vk::PipelineCache,
    pipelines: HashMap<(Variant, Culling, vk::SampleCountFlags), vk::Pipeline>,
    compute_pipelines: HashMap<Variant, vk::Pipeline>,
}

impl Pipelines {
    pub fn new(ctx: &Arc<Context>) -> Result<Self, RasterError> {
        let stages = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT;
        let binding = |b: u32, ty, stages| {
            vk::DescriptorSetLayoutBinding::default()
                .binding(b)
                .descriptor_type(ty)
                .descriptor_count(1)
                .stage_flags(stages)
        };
        let (storage, uniform) = (
            vk::DescriptorType::STORAGE_BUFFER,
            vk::DescriptorType::UNIFORM_BUFFER,
        );
        // Binding 2, the lit colours, is written only for scenes with PRELIT objects; binding
        // 3 is the lights again, as a uniform window that each draw places (UNIFORM_LIGHTS).
        let bindings = [
            binding(0, storage, stages),
            binding(1, storage, stages),
            binding(2, storage, stages),
            binding(3, vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC, stages),
        ];
        let compute = vk::ShaderStageFlags::COMPUTE;
        let compute_bindings: Vec<_> = [uniform, uniform, storage, storage]
            .into_iter()
            .enumerate()
            .map(|(b, ty)| binding(b as u32, ty, compute))
            .collect();
        let d = &ctx.device;
        let mut this = Self {
            ctx: ctx.clone(),
            set_layout: vk::DescriptorSetLayout::null(),
            texture_set_layout: vk::DescriptorSetLayout::null(),
            layout: vk::PipelineLayout::null(),
            compute_set_layout: vk::DescriptorSetLayout::null(),
            compute_layout: vk::PipelineLayout::null(),
            cache: vk::PipelineCache::null(),
            pipelines: HashMap::new(),
            compute_pipelines: HashMap::new(),
        };
        // SAFETY: valid create infos; `this` destroys whatever was created if a later step fails.
        this.set_layout = unsafe {
            d.create_descriptor_set_layout(
                &vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings),
                None,
            )
        }
        .call("vkCreateDescriptorSetLayout")?;
        let texture_bindings = super::texture::set_layout_bindings();
        this.texture_set_layout = unsafe {
            d.create_descriptor_set_layout(
                &vk::DescriptorSetLayoutCreateInfo::default().bindings(&texture_bindings),
                None,
            )
        }
        .call("vkCreateDescriptorSetLayout")?;
        let ranges = [vk::PushConstantRange::default()
            .stage_flags(stages)
            .size(PUSH_CONSTANT_BYTES)];
        // Set 1 binds the diffuse texture, set 2 the opacity texture, each an image and its
        // sampler; a variant that samples neither binds neither.
        let set_layouts = [
            this.set_layout,
            this.texture_set_layout,
            this.texture_set_layout,
        ];
        this.layout = unsafe {
            d.create_pipeline_layout(
                &vk::PipelineLayoutCreateInfo::default()
                    .set_layouts(&set_layouts)
                    .push_constant_ranges(&ranges),
                None,
            )
        }
        .call("vkCreatePipelineLayout")?;
        this.compute_set_layout = unsafe {
            d.create_descriptor_set_layout(
                &vk::DescriptorSetLayoutCreateInfo::default().bindings(&compute_bindings),
                None,
            )
        }
        .call("vkCreateDescriptorSetLayout")?;
        let compute_ranges = [vk::PushConstantRange::default()
            .stage_flags(compute)
            .size(PUSH_CONSTANT_BYTES)];
        let compute_sets = [this.compute_set_layout];
        this.compute_layout = unsafe {
            d.create_pipeline_layout(
                &vk::PipelineLayoutCreateInfo::default()
                    .set_layouts(&compute_sets)
                    .push_constant_ranges(&compute_ranges),
                None,
            )
        }
        .call("vkCreatePipelineLayout")?;
        this.cache =
            unsafe { d.create_pipeline_cache(&vk::PipelineCacheCreateInfo::default(), None) }
                .call("vkCreatePipelineCache")?;
        Ok(this)
    }

    /// Number of pipelines created so far.
    pub fn len(&self) -> usize {
        self.pipelines.len()
    }

    /// The pipeline for `variant` with `culling`, in a render pass with `samples` and, with AOVs, three
    /// colour attachments. Pipelines of compatible render passes are reused.
    pub fn get(
        &mut self,
        variant: Variant,
        culling: Culling,
        render_pass: vk::RenderPass,
        samples: vk::SampleCountFlags,
    ) -> Result<vk::Pipeline, RasterError> {
        if let Some(&p) = self.pipelines.get(&(variant, culling, samples)) {
            return Ok(p);
        }
        let p = self.create(variant, culling, render_pass, samples)?;
        self.pipelines.insert((variant, culling, samples), p);
        Ok(p)
    }

    /// The compute pipeline of a PRELIT `variant`'s lighting pass.
    pub fn compute(&mut self, variant: Variant) -> Result<vk::Pipeline, RasterError> {
        if let Some(&p) = self.compute_pipelines.get(&variant) {
            return Ok(p);
        }
        let spirv = variant
            .compute_spirv()
            .ok_or_else(|| RasterError::MissingVariant(format!("{} (compute)", variant.name())))?;
        let module = self.module(spirv)?;
        let info = vk::ComputePipelineCreateInfo::default()
            .stage(
                vk::PipelineShaderStageCreateInfo::default()
                    .stage(vk::ShaderStageFlags::COMPUTE)
                    .module(module)
                    .name(c"main"),
            )
            .layout(self.compute_layout)
            // The pass dispatches the workgroups of drawn clusters only (culled_clusters).
            .flags(vk::PipelineCreateFlags::DISPATCH_BASE);
        let d = &self.ctx.device;
        // SAFETY: every pointer in `info` lives until the call returns.
        let result = unsafe { d.create_compute_pipelines(self.cache, &[info], None) };
        unsafe { d.destroy_shader_module(module, None) };
        let p = result.map_err(|(_, e)| RasterError::Vulkan {
            call: "vkCreateComputePipelines",
            result: e,
        })?[0];
        self.compute_pipelines.insert(variant, p);
        Ok(p)
    }

    fn module(&self, bytes: &[u8]) -> Result<vk::ShaderModule, RasterError> {
        let words = ash::util::read_spv(&mut Cursor::new(bytes))
            .map_err(|e| RasterError::Option(format!("corrupt embedded SPIR-V: {e}")))?;
        // SAFETY: validated SPIR-V from build.rs.
        unsafe {
            self.ctx
                .device
                .create_shader_module(&vk::ShaderModuleCreateInfo::default().code(&words), None)
        }
        .call("vkCreateShaderModule")
    }

    fn create(
        &self,
        variant: Variant,
        culling: Culling,
        render_pass: vk::RenderPass,
        samples: vk::SampleCountFlags,
    ) -> Result<vk::Pipeline, RasterError> {
        let (vs, fs) = variant
            .spirv()
            .ok_or_else(|| RasterError::MissingVariant(variant.name()))?;
        let d = &self.ctx.device;
        let vert = self.module(vs)?;
        let frag = match self.module(fs) {
            Ok(f) => f,
            Err(e) => {
                unsafe { d.destroy_shader_module(vert, None) };
                return Err(e);
            }
        };
        let stages = [
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::VERTEX)
                .module(vert)
                .name(c"main"),
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::FRAGMENT)
                .module(frag)
                .name(c"main"),
        ];
        let attribute_count = if variant.face_normal() { 3 } else { 2 };
        let textured = variant.has(super::variant::FLAG_TEXTURE);
        let mut attributes: Vec<_> = (0..attribute_count)
            .map(|i| {
                vk::VertexInputAttributeDescription::default()
                    .location(i)
                    .binding(0)
                    .format(vk::Format::R32G32B32_SFLOAT)
                    .offset(i * 12)
            })
            .collect();
        if textured {
            // Texture coordinates after the vec3 attributes, at location 3.
            attributes.push(
                vk::VertexInputAttributeDescription::default()
                    .location(3)
                    .binding(0)
                    .format(vk::Format::R32G32_SFLOAT)
                    .offset(attribute_count * 12),
            );
        }
        let mut stride = attribute_count * 12 + if textured { 8 } else { 0 };
        if variant.has(super::variant::FLAG_OPACITY) {
            // The opacity texture's coordinates after the diffuse ones, at location 5.
            attributes.push(
                vk::VertexInputAttributeDescription::default()
                    .location(5)
                    .binding(0)
                    .format(vk::Format::R32G32_SFLOAT)
                    .offset(stride),
            );
            stride += 8;
        }
        if variant.vertex_color() {
            // The colour last, at location 4.
            attributes.push(
                vk::VertexInputAttributeDescription::default()
                    .location(4)
                    .binding(0)
                    .format(vk::Format::R32G32B32A32_SFLOAT)
                    .offset(stride),
            );
            stride += 16;
        }
        let binding = [vk::VertexInputBindingDescription::default()
            .binding(0)
            .stride(stride)
            .input_rate(vk::VertexInputRate::VERTEX)];
        let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(&binding)
            .vertex_attribute_descriptions(&attributes);
        let assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
            .topology(vk::PrimitiveTopology::TRIANGLE_LIST);
        let viewport = vk::PipelineViewportStateCreateInfo::default()
            .viewport_count(1)
            .scissor_count(1);
        // With the y flip of gl_to_vulkan_clip, Vulkan's counter-clockwise (in framebuffer
        // coordinates, y down) is OpenGL's counter-clockwise (window coordinates, y up).
        let raster = vk::PipelineRasterizationStateCreateInfo::default()
            .polygon_mode(vk::PolygonMode::FILL)
            .cull_mode(culling.mode)
            .front_face(culling.front_face)
            .line_width(1.0);
        let multisample =
            vk::PipelineMultisampleStateCreateInfo::default().rasterization_samples(samples);
        let depth = vk::PipelineDepthStencilStateCreateInfo::default()
            .depth_test_enable(true)
            .depth_write_enable(true)
            .depth_compare_op(vk::CompareOp::LESS);
        let attachment_count = if variant.has(super::variant::FLAG_AOV) {
            3
        } else {
            1
        };
        let blend_attachments = vec![
            vk::PipelineColorBlendAttachmentState::default()
                .color_write_mask(vk::ColorComponentFlags::RGBA);
            attachment_count
        ];
        let blend =
            vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachments);
        let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
        let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
        let info = vk::GraphicsPipelineCreateInfo::default()
            .stages(&stages)
            .vertex_input_state(&vertex_input)
            .input_assembly_state(&assembly)
            .viewport_state(&viewport)
            .rasterization_state(&raster)
            .multisample_state(&multisample)
            .depth_stencil_state(&depth)
            .color_blend_state(&blend)
            .dynamic_state(&dynamic)
            .layout(self.layout)
            .render_pass(render_pass)
            .subpass(0);
        // SAFETY: every pointer in `info` lives until the call returns.
        let result = unsafe { d.create_graphics_pipelines(self.cache, &[info], None) };
        unsafe {
            d.destroy_shader_module(vert, None);
            d.destroy_shader_module(frag, None);
        }
        let pipelines = result.map_err(|(_, e)| RasterError::Vulkan {
            call: "vkCreateGraphicsPipelines",
            result: e,
        })?;
        Ok(pipelines[0])
    }
}

impl Drop for Pipelines {
    fn drop(&mut self) {
        // SAFETY: the renderer is idle when dropped; null handles are ignored.
        unsafe {
            let d = &self.ctx.device;
            for (_, p) in self.pipelines.drain() {
                d.destroy_pipeline(p, None);
            }
            for (_, p) in self.compute_pipelines.drain() {
                d.destroy_pipeline(p, None);
            }
            d.destroy_pipeline_cache(self.cache, None);
            d.destroy_pipeline_layout(self.layout, None);
            d.destroy_pipeline_layout(self.compute_layout, None);
            d.destroy_descriptor_set_layout(self.compute_set_layout, None);
            d.destroy_descriptor_set_layout(self.set_layout, None);
            d.destroy_descriptor_set_layout(self.texture_set_layout, None);
        }
    }
}
