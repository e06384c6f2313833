//! Gouraud lighting as a compute pass (the PRELIT variants): before each frame's draws, one
//! dispatch per PRELIT object evaluates `shade()` for each of its vertices into a storage
//! buffer (`shaders/light_vertices.comp`), and the draw's vertex stage reads the colours back
//! by vertex index. The arithmetic is the vertex stage's own, so the image is the same to the
//! bit; the gain is that lavapipe runs a dispatch on all its threads and each vertex once,
//! where a draw's vertex stage runs on the submitting thread alone and shades a vertex again
//! whenever it falls out of the draw module's vertex cache.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::context::Context;
use super::error::{RasterError, VkContext};
use super::gpu_scene::{GpuObject, OBJECT_FLOATS};
use super::memory::Buffer;
use super::pipeline::Pipelines;
use super::variant::{FLAG_SEPARATE_SPECULAR, FLAG_TWO_SIDED, Variant};

/// Meshes with at least this many vertices are lit by the compute pass (when their variant
/// can be: see [`Variant::with_prelit`]); smaller ones, where a dispatch and its barrier cost
/// more than the vertex stage saves, are lit in the vertex stage.
pub const MIN_VERTICES: usize = 20_000;

/// Invocations per workgroup, as `local_size_x` in `shaders/light_vertices.comp`.
const WORKGROUP: u32 = 64;

/// Where the object's word `lights.y` (its first vertex in the lit buffer, in units of its
/// stride) sits in the shader's `Object` struct: the last uvec4's second word.
const FIRST_LIT_WORD: usize = OBJECT_FLOATS - 3;

/// Whether an object of `vertices` vertices is lit by the compute pass: `forced` says so
/// (`RasterOptions::compute_lighting`), else its size.
pub fn wanted(forced: Option<bool>, vertices: usize) -> bool {
    forced.unwrap_or(vertices >= MIN_VERTICES)
}

/// vec4s per vertex in the lit buffer (`LIT_STRIDE` of `shaders/include/prelit.glsl`).
fn stride(variant: Variant) -> u64 {
    let sides = if variant.has(FLAG_TWO_SIDED) { 2 } else { 1 };
    if variant.has(FLAG_SEPARATE_SPECULAR) {
        2 * sides
    } else {
        sides
    }
}

/// One PRELIT object's dispatch.
struct Dispatch {
    object: usize,
    variant: Variant,
    vertex_set: vk::DescriptorSet,
    groups: u32,
}

/// The lit buffer (set 0, binding 2) and each PRELIT object's vertex set and dispatch size.
pub(crate) struct PrelitPass {
    ctx: Arc<Context>,
    lit: Buffer,
    pool: vk::DescriptorPool,
    dispatches: Vec<Dispatch>,
}

impl PrelitPass {
    /// The pass for the PRELIT objects among `objects` (`vertices[i]`: object `i`'s mesh's
    /// vertex count, an upper bound of its buffer's), or `None` when there are none. Writes
    /// each one's first lit vertex into its words of `object_words` (before that buffer is
    /// made).
    pub fn new(
        ctx: &Arc<Context>,
        pipelines: &Pipelines,
        objects: &[GpuObject],
        vertices: &[usize],
        object_words: &mut [f32],
    ) -> Result<Option<Self>, RasterError> {
        let prelit: Vec<usize> = (0..objects.len())
            .filter(|&i| objects[i].variant.prelit() && objects[i].index_count > 0)
            .collect();
        if prelit.is_empty() {
            return Ok(None);
        }
        // Each object's run starts at a multiple of 4 vec4s, so that it is a whole number of
        // its strides (1, 2 or 4) in.
        let mut next = 0u64;
        let mut first = Vec::with_capacity(prelit.len());
        for &i in &prelit {
            let s = stride(objects[i].variant);
            let at = next.div_ceil(4) * 4;
            let first_vertex = u32::try_from(at / s).map_err(|_| too_big(vertices[i]))?;
            object_words[i * OBJECT_FLOATS + FIRST_LIT_WORD] = f32::from_bits(first_vertex);
            first.push(at);
            next = at + vertices[i] as u64 * s;
        }
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let lit = Buffer::new(
            ctx,
            "lit vertices",
            next * 16,
            storage,
            MemoryLocation::GpuOnly,
        )?;
        let d = &ctx.device;
        let count = prelit.len() as u32;
        let sizes = [vk::DescriptorPoolSize {
            ty: vk::DescriptorType::STORAGE_BUFFER,
            descriptor_count: count,
        }];
        // SAFETY: valid create info; the pool is destroyed by Drop.
        let pool = unsafe {
            d.create_descriptor_pool(
                &vk::DescriptorPoolCreateInfo::default()
                    .max_sets(count)
                    .pool_sizes(&sizes),
                None,
            )
        }
        .call("vkCreateDescriptorPool")?;
        let mut this = Self {
            ctx: ctx.clone(),
            lit,
            pool,
            dispatches: Vec::with_capacity(prelit.len()),
        };
        let layouts = vec![pipelines.vertex_set_layout; prelit.len()];
        let sets = unsafe {
            d.allocate_descriptor_sets(
                &vk::DescriptorSetAllocateInfo::default()
                    .descriptor_pool(pool)
                    .set_layouts(&layouts),
            )
        }
        .call("vkAllocateDescriptorSets")?;
        for (&i, set) in prelit.iter().zip(sets) {
            let o = &objects[i];
            let info = [vk::DescriptorBufferInfo {
                buffer: o.mesh.vertices.buffer,
                offset: 0,
                range: vk::WHOLE_SIZE,
            }];
            let write = vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(0)
                .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                .buffer_info(&info);
            // SAFETY: the set and buffer are live; the buffer lives as long as the scene.
            unsafe { d.update_descriptor_sets(&[write], &[]) };
            let groups = (vertices[i] as u64).div_ceil(WORKGROUP as u64);
            this.dispatches.push(Dispatch {
                object: i,
                variant: o.variant,
                vertex_set: set,
                groups: u32::try_from(groups).map_err(|_| too_big(vertices[i]))?,
            });
        }
        Ok(Some(this))
    }

    /// Binds the lit buffer at binding 2 of the scene's set 0.
    pub fn write_scene_set(&self, set: vk::DescriptorSet) {
        let info = [vk::DescriptorBufferInfo {
            buffer: self.lit.buffer,
            offset: 0,
            range: vk::WHOLE_SIZE,
        }];
        let write = vk::WriteDescriptorSet::default()
            .dst_set(set)
            .dst_binding(2)
            .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
            .buffer_info(&info);
        // SAFETY: both live; the scene keeps the buffer as long as the set.
        unsafe { self.ctx.device.update_descriptor_sets(&[write], &[]) };
    }

    /// Records the dispatches (outside a render pass) and the barrier that makes their colours
    /// visible to the vertex stage. `push(i)`: object `i`'s push constants.
    ///
    /// # Safety
    /// `cb` is recording, outside a render pass; `scene_set` is the scene's set 0.
    pub unsafe fn record(
        &self,
        cb: vk::CommandBuffer,
        pipelines: &mut Pipelines,
        scene_set: vk::DescriptorSet,
        push: impl Fn(usize) -> Vec<u8>,
    ) -> Result<(), RasterError> {
        let d = &self.ctx.device;
        let mut bound = vk::Pipeline::null();
        for x in &self.dispatches {
            let p = pipelines.compute(x.variant)?;
            // SAFETY: per this function's contract; every handle belongs to this device.
            unsafe {
                if p != bound {
                    d.cmd_bind_pipeline(cb, vk::PipelineBindPoint::COMPUTE, p);
                    bound = p;
                }
                d.cmd_bind_descriptor_sets(
                    cb,
                    vk::PipelineBindPoint::COMPUTE,
                    pipelines.compute_layout,
                    0,
                    &[scene_set, x.vertex_set],
                    &[],
                );
                d.cmd_push_constants(
                    cb,
                    pipelines.compute_layout,
                    vk::ShaderStageFlags::COMPUTE,
                    0,
                    &push(x.object),
                );
                d.cmd_dispatch(cb, x.groups, 1, 1);
            }
        }
        let barrier = vk::MemoryBarrier::default()
            .src_access_mask(vk::AccessFlags::SHADER_WRITE)
            .dst_access_mask(vk::AccessFlags::SHADER_READ);
        // SAFETY: as above.
        unsafe {
            d.cmd_pipeline_barrier(
                cb,
                vk::PipelineStageFlags::COMPUTE_SHADER,
                vk::PipelineStageFlags::VERTEX_SHADER,
                vk::DependencyFlags::empty(),
                &[barrier],
                &[],
                &[],
            )
        };
        Ok(())
    }
}

fn too_big(vertices: usize) -> RasterError {
    RasterError::Option(format!(
        "a mesh of {vertices} vertices is too big for the compute lighting pass"
    ))
}

impl Drop for PrelitPass {
    fn drop(&mut self) {
        // SAFETY: frames wait for their fence, so the pool is idle; sets go with the pool.
        unsafe { self.ctx.device.destroy_descriptor_pool(self.pool, None) };
    }
}
