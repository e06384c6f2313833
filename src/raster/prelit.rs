//! Gouraud lighting as a compute pass (the PRELIT variants): before each frame's draws, one
//! dispatch per PRELIT object evaluates `shade()` for each of its vertices into a storage
//! buffer (`shaders/light_vertices.comp`), and the draw's vertex stage reads the colours back
//! by vertex index. The arithmetic is the vertex stage's own, so the image is the same to the
//! bit; the gain is that lavapipe runs a dispatch on all its threads and each vertex once,
//! where a draw's vertex stage runs on the submitting thread alone and shades a vertex again
//! whenever it falls out of the draw module's vertex cache. The pass reads its object and that
//! object's lights from uniform buffers (one set per object): llvmpipe loads storage-buffer data
//! once per invocation, and with storage buffers the pass was slower than the vertex stage.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::context::Context;
use super::error::{RasterError, VkContext};
use super::gpu_scene::{GpuObject, LIGHT_FLOATS, OBJECT_FLOATS};
use super::memory::Buffer;
use super::pipeline::Pipelines;
use super::variant::{FLAG_SEPARATE_SPECULAR, FLAG_TWO_SIDED, Variant};

/// Meshes with at least this many vertices are lit by the compute pass (when their variant
/// can be: see [`Variant::with_prelit`]); smaller ones, where a dispatch and its barrier cost
/// more than the vertex stage saves, are lit in the vertex stage.
pub const MIN_VERTICES: usize = 20_000;

/// Invocations per workgroup, as `local_size_x` in `shaders/light_vertices.comp`.
pub const WORKGROUP: u32 = 64;

/// Where the object's words `lights.x` (its first light) and `lights.y` (its first vertex in
/// the lit buffer, in units of its stride) sit in the shader's `Object` struct.
const FIRST_LIGHT_WORD: usize = OBJECT_FLOATS - 4;
const FIRST_LIT_WORD: usize = OBJECT_FLOATS - 3;

/// Lights the pass's uniform block holds (`MAX_UNIFORM_LIGHTS` in lighting.glsl): 170 rows
/// of 96 bytes fit the 16 KiB uniform range every Vulkan device allows.
pub const MAX_UNIFORM_LIGHTS: u32 = 170;

/// Words of an object's uniform blocks: its lights, then its `Object`, each block starting at
/// a multiple of 256 bytes (the largest `minUniformBufferOffsetAlignment` Vulkan allows).
const LIGHTS_BLOCK_WORDS: usize = (MAX_UNIFORM_LIGHTS as usize * LIGHT_FLOATS).div_ceil(64) * 64;
const UNIFORM_WORDS: usize = LIGHTS_BLOCK_WORDS + OBJECT_FLOATS.div_ceil(64) * 64;

/// Byte offset of `object_index` in the push constants (after the vec4 global ambient).
const OBJECT_INDEX_BYTE: usize = 16;

/// Whether an object of `vertices` vertices that `lights` lights reach is lit by the compute
/// pass: `forced` says so (`RasterOptions::compute_lighting`), else its size; never with more
/// lights than the pass's uniform block holds.
pub fn wanted(forced: Option<bool>, vertices: usize, lights: u32) -> bool {
    lights <= MAX_UNIFORM_LIGHTS && forced.unwrap_or(vertices >= MIN_VERTICES)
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
    /// Its lights and object (uniform), the lit buffer and its vertices (storage).
    set: vk::DescriptorSet,
    /// Runs `(first, count)` of workgroups: the vertices its drawn clusters use.
    groups: Vec<(u32, u32)>,
}

/// The lit buffer (binding 2 of the draws' set 0), each PRELIT object's uniform blocks, set
/// and dispatch size.
pub(crate) struct PrelitPass {
    ctx: Arc<Context>,
    lit: Buffer,
    uniforms: Buffer,
    pool: vk::DescriptorPool,
    dispatches: Vec<Dispatch>,
}

impl PrelitPass {
    /// The pass for the PRELIT objects among `objects` (`vertices[i]`: object `i`'s mesh's
    /// vertex count, an upper bound of its buffer's), or `None` when there are none. Writes
    /// each one's first lit vertex into its words of `object_words` (before that buffer is
    /// made); `light_words` is the lights buffer the objects' runs index.
    pub fn new(
        ctx: &Arc<Context>,
        pipelines: &Pipelines,
        objects: &[GpuObject],
        vertices: &[usize],
        object_words: &mut [f32],
        light_words: &[f32],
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
        let mut uniforms = Vec::with_capacity(prelit.len() * UNIFORM_WORDS);
        for &i in &prelit {
            let s = stride(objects[i].variant);
            let at = next.div_ceil(4) * 4;
            let first_vertex = u32::try_from(at / s).map_err(|_| too_big(vertices[i]))?;
            let words = &mut object_words[i * OBJECT_FLOATS..(i + 1) * OBJECT_FLOATS];
            words[FIRST_LIT_WORD] = f32::from_bits(first_vertex);
            next = at + vertices[i] as u64 * s;
            // The pass's uniform blocks: the object's lights from row 0, then the object.
            let first_light = words[FIRST_LIGHT_WORD].to_bits() as usize;
            let rows = objects[i].light_count as usize;
            let start = uniforms.len();
            uniforms.extend(&light_words[first_light * LIGHT_FLOATS..][..rows * LIGHT_FLOATS]);
            uniforms.resize(start + LIGHTS_BLOCK_WORDS, 0.0);
            uniforms.extend(&*words);
            uniforms[start + LIGHTS_BLOCK_WORDS + FIRST_LIGHT_WORD] = f32::from_bits(0);
            uniforms.resize(start + UNIFORM_WORDS, 0.0);
        }
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let lit = Buffer::new(
            ctx,
            "lit vertices",
            next * 16,
            storage,
            MemoryLocation::GpuOnly,
        )?;
        let bits: Vec<u32> = uniforms.iter().map(|x| x.to_bits()).collect();
        let uniform_buffer = vk::BufferUsageFlags::UNIFORM_BUFFER;
        let uniforms = Buffer::with_words(ctx, "lighting pass uniforms", &bits, uniform_buffer)?;
        let d = &ctx.device;
        let count = prelit.len() as u32;
        let sizes = [
            vk::DescriptorPoolSize {
                ty: vk::DescriptorType::UNIFORM_BUFFER,
                descriptor_count: 2 * count,
            },
            vk::DescriptorPoolSize {
                ty: vk::DescriptorType::STORAGE_BUFFER,
                descriptor_count: 2 * count,
            },
        ];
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
            uniforms,
            pool,
            dispatches: Vec::with_capacity(prelit.len()),
        };
        let layouts = vec![pipelines.compute_set_layout; prelit.len()];
        let sets = unsafe {
            d.allocate_descriptor_sets(
                &vk::DescriptorSetAllocateInfo::default()
                    .descriptor_pool(pool)
                    .set_layouts(&layouts),
            )
        }
        .call("vkAllocateDescriptorSets")?;
        for (k, (&i, set)) in prelit.iter().zip(sets).enumerate() {
            let o = &objects[i];
            let block = (k * UNIFORM_WORDS * 4) as u64;
            let info = |buffer, offset, range| {
                [vk::DescriptorBufferInfo {
                    buffer,
                    offset,
                    range,
                }]
            };
            let lights_bytes = (LIGHTS_BLOCK_WORDS * 4) as u64;
            let infos = [
                info(this.uniforms.buffer, block, MAX_UNIFORM_LIGHTS as u64 * 96),
                info(
                    this.uniforms.buffer,
                    block + lights_bytes,
                    OBJECT_FLOATS as u64 * 4,
                ),
                info(this.lit.buffer, 0, vk::WHOLE_SIZE),
                info(o.mesh.vertices.buffer, 0, vk::WHOLE_SIZE),
            ];
            let types = [
                vk::DescriptorType::UNIFORM_BUFFER,
                vk::DescriptorType::UNIFORM_BUFFER,
                vk::DescriptorType::STORAGE_BUFFER,
                vk::DescriptorType::STORAGE_BUFFER,
            ];
            let writes: Vec<_> = (0..4)
                .map(|b| {
                    vk::WriteDescriptorSet::default()
                        .dst_set(set)
                        .dst_binding(b as u32)
                        .descriptor_type(types[b])
                        .buffer_info(&infos[b])
                })
                .collect();
            // SAFETY: the set and buffers are live; the buffers live as long as the scene.
            unsafe { d.update_descriptor_sets(&writes, &[]) };
            let all = (vertices[i] as u64).div_ceil(WORKGROUP as u64);
            let all = u32::try_from(all).map_err(|_| too_big(vertices[i]))?;
            this.dispatches.push(Dispatch {
                object: i,
                variant: o.variant,
                set,
                groups: o.lit_groups.clone().unwrap_or_else(|| vec![(0, all)]),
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
    /// `cb` is recording, outside a render pass.
    pub unsafe fn record(
        &self,
        cb: vk::CommandBuffer,
        pipelines: &mut Pipelines,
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
                    &[x.set],
                    &[],
                );
                // The pass's object block holds this object alone, at index 0.
                let mut push = push(x.object);
                push[OBJECT_INDEX_BYTE..OBJECT_INDEX_BYTE + 4].copy_from_slice(&0u32.to_ne_bytes());
                d.cmd_push_constants(
                    cb,
                    pipelines.compute_layout,
                    vk::ShaderStageFlags::COMPUTE,
                    0,
                    &push,
                );
                for &(first, count) in &x.groups {
                    d.cmd_dispatch_base(cb, first, 0, 0, count, 1, 1);
                }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn big_meshes_with_lights_that_fit_the_uniform_block_take_the_pass() {
        assert!(wanted(None, MIN_VERTICES, 8));
        assert!(!wanted(None, MIN_VERTICES - 1, 8));
        assert!(wanted(Some(true), 3, MAX_UNIFORM_LIGHTS));
        assert!(!wanted(Some(true), 3, MAX_UNIFORM_LIGHTS + 1));
        assert!(!wanted(Some(false), 10 * MIN_VERTICES, 1));
        // The blocks fit the ranges bound, each at a multiple of 256 bytes.
        assert!(LIGHTS_BLOCK_WORDS * 4 >= MAX_UNIFORM_LIGHTS as usize * LIGHT_FLOATS * 4);
        assert_eq!(LIGHTS_BLOCK_WORDS % 64, 0);
        assert_eq!(UNIFORM_WORDS % 64, 0);
        assert!(MAX_UNIFORM_LIGHTS as usize * LIGHT_FLOATS * 4 <= 16384);
    }
}
