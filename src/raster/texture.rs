//! Textures on the GPU: an image holding the scene texture's whole mipmap chain as built in
//! the scene model (Mesa's box filter, src/scene/texture/mipmap.rs), in an sRGB or UNORM
//! format so that sampling decodes colour textures to linear before filtering, as an
//! `GL_SRGB8_ALPHA8` texture does; a sampler with OpenGL's filters and wraps; and the
//! descriptor set a textured object binds (set 1 for its diffuse texture, set 2 for its opacity
//! texture, one layout). Untextured objects have none of this.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};

use super::commands::{
    ImageUse, begin_one_time, color_copy, color_range, submit_and_wait, transition,
};
use super::context::Context;
use super::error::{RasterError, VkContext};
use super::memory::Buffer;
use crate::scene::texture::{ColorSpace, MagFilter, Sampler, TextureImage, Wrap};

/// `GL_TEXTURE_ENV_MODE` as the shader's `pc.texture_env` reads it.
pub fn env_code(env: crate::scene::texture::TexEnv) -> u32 {
    use crate::scene::texture::TexEnv;
    match env {
        TexEnv::Modulate => 0,
        TexEnv::Replace => 1,
        TexEnv::Decal => 2,
    }
}

/// The bindings of descriptor sets 1 and 2: the sampled image and its sampler (fragment stage).
pub fn set_layout_bindings() -> [vk::DescriptorSetLayoutBinding<'static>; 2] {
    [
        vk::DescriptorSetLayoutBinding::default()
            .binding(0)
            .descriptor_type(vk::DescriptorType::SAMPLED_IMAGE)
            .descriptor_count(1)
            .stage_flags(vk::ShaderStageFlags::FRAGMENT),
        vk::DescriptorSetLayoutBinding::default()
            .binding(1)
            .descriptor_type(vk::DescriptorType::SAMPLER)
            .descriptor_count(1)
            .stage_flags(vk::ShaderStageFlags::FRAGMENT),
    ]
}

/// Points descriptor set `set` (of [`set_layout_bindings`]) at `texture`'s view and sampler.
pub(crate) fn write_set(d: &ash::Device, set: vk::DescriptorSet, texture: &GpuTexture) {
    let image = [vk::DescriptorImageInfo::default()
        .image_view(texture.view)
        .image_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)];
    let sampler = [vk::DescriptorImageInfo::default().sampler(texture.sampler)];
    let writes = [
        vk::WriteDescriptorSet::default()
            .dst_set(set)
            .dst_binding(0)
            .descriptor_type(vk::DescriptorType::SAMPLED_IMAGE)
            .image_info(&image),
        vk::WriteDescriptorSet::default()
            .dst_set(set)
            .dst_binding(1)
            .descriptor_type(vk::DescriptorType::SAMPLER)
            .image_info(&sampler),
    ];
    // SAFETY: `set` is a live set of this layout, not in use by a pending command buffer.
    unsafe { d.update_descriptor_sets(&writes, &[]) };
}

fn address_mode(w: Wrap) -> vk::SamplerAddressMode {
    match w {
        Wrap::Repeat => vk::SamplerAddressMode::REPEAT,
        Wrap::ClampToEdge => vk::SamplerAddressMode::CLAMP_TO_EDGE,
        Wrap::MirroredRepeat => vk::SamplerAddressMode::MIRRORED_REPEAT,
    }
}

/// OpenGL's sampler state in Vulkan terms. A non-mipmap minification filter samples level 0
/// only: `maxLod = 0.25`, the Vulkan specification's way of emulating it (the LOD still decides
/// between the magnification and minification filters).
pub fn sampler_info(s: &Sampler, levels: u32) -> vk::SamplerCreateInfo<'static> {
    let filter = |linear| {
        if linear {
            vk::Filter::LINEAR
        } else {
            vk::Filter::NEAREST
        }
    };
    let mipmap_mode = if s.min_filter.linear_levels() {
        vk::SamplerMipmapMode::LINEAR
    } else {
        vk::SamplerMipmapMode::NEAREST
    };
    let max_lod = if s.min_filter.uses_mipmaps() {
        (levels - 1) as f32
    } else {
        0.25
    };
    vk::SamplerCreateInfo::default()
        .mag_filter(filter(s.mag_filter == MagFilter::Linear))
        .min_filter(filter(s.min_filter.linear_texels()))
        .mipmap_mode(mipmap_mode)
        .address_mode_u(address_mode(s.wrap_s))
        .address_mode_v(address_mode(s.wrap_t))
        .address_mode_w(vk::SamplerAddressMode::REPEAT)
        .min_lod(0.0)
        .max_lod(max_lod)
        .anisotropy_enable(false)
        .unnormalized_coordinates(false)
}

/// One uploaded texture: image, view and sampler.
pub(crate) struct GpuTexture {
    ctx: Arc<Context>,
    image: vk::Image,
    pub view: vk::ImageView,
    pub sampler: vk::Sampler,
    allocation: Option<Allocation>,
}

impl GpuTexture {
    /// Uploads every level of `texture` with `cb` (idle; this waits on `fence` before it
    /// returns) and makes its sampler.
    pub fn upload(
        ctx: &Arc<Context>,
        cb: vk::CommandBuffer,
        fence: vk::Fence,
        texture: &TextureImage,
        sampler: &Sampler,
    ) -> Result<Self, RasterError> {
        let d = &ctx.device;
        let format = match texture.color_space {
            ColorSpace::Srgb => vk::Format::R8G8B8A8_SRGB,
            ColorSpace::Linear => vk::Format::R8G8B8A8_UNORM,
        };
        let levels = texture.levels.len() as u32;
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(format)
            .extent(vk::Extent3D {
                width: texture.width(),
                height: texture.height(),
                depth: 1,
            })
            .mip_levels(levels)
            .array_layers(1)
            .samples(vk::SampleCountFlags::TYPE_1)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::SAMPLED)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: valid create infos on a live device; `this` frees what was made on failure.
        let image = unsafe { d.create_image(&info, None) }.call("vkCreateImage")?;
        let mut this = Self {
            ctx: ctx.clone(),
            image,
            view: vk::ImageView::null(),
            sampler: vk::Sampler::null(),
            allocation: None,
        };
        let requirements = unsafe { d.get_image_memory_requirements(image) };
        let allocation = ctx
            .allocator()
            .allocate(&AllocationCreateDesc {
                name: "texture",
                requirements,
                location: MemoryLocation::GpuOnly,
                linear: false,
                allocation_scheme: AllocationScheme::GpuAllocatorManaged,
            })
            .map_err(|e| match e {
                gpu_allocator::AllocationError::OutOfMemory => RasterError::OutOfMemory {
                    what: format!("texture `{}`", texture.source.display()),
                    requested: requirements.size,
                    limit: None,
                    device: ctx.info.name.clone(),
                },
                other => other.into(),
            })?;
        let bound = unsafe { d.bind_image_memory(image, allocation.memory(), allocation.offset()) };
        this.allocation = Some(allocation);
        bound.call("vkBindImageMemory")?;
        let range = color_range(levels);
        this.view = unsafe {
            d.create_image_view(
                &vk::ImageViewCreateInfo::default()
                    .image(image)
                    .view_type(vk::ImageViewType::TYPE_2D)
                    .format(format)
                    .subresource_range(range),
                None,
            )
        }
        .call("vkCreateImageView")?;
        this.sampler = unsafe { d.create_sampler(&sampler_info(sampler, levels), None) }
            .call("vkCreateSampler")?;

        let bytes: Vec<u8> = texture
            .levels
            .iter()
            .flat_map(|l| l.rgba8.iter().copied())
            .collect();
        let words: Vec<u32> = bytes
            .chunks(4)
            .map(|c| u32::from_ne_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        let staging = Buffer::with_words(
            ctx,
            "texture staging",
            &words,
            vk::BufferUsageFlags::TRANSFER_SRC,
        )?;
        let mut offset = 0u64;
        let regions: Vec<_> = texture
            .levels
            .iter()
            .enumerate()
            .map(|(i, l)| {
                let region = color_copy(offset, i as u32, 0, (l.width, l.height));
                offset += l.rgba8.len() as u64;
                region
            })
            .collect();
        // SAFETY: `cb` is idle; the submission is waited for before `staging` drops.
        unsafe {
            begin_one_time(d, cb)?;
            transition(
                d,
                cb,
                image,
                range,
                ImageUse::DISCARD,
                ImageUse::TRANSFER_DST,
            );
            d.cmd_copy_buffer_to_image(
                cb,
                staging.buffer,
                image,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &regions,
            );
            transition(
                d,
                cb,
                image,
                range,
                ImageUse::TRANSFER_DST,
                ImageUse::FRAGMENT_SAMPLED,
            );
            submit_and_wait(d, ctx.queue, cb, fence)?;
        }
        Ok(this)
    }
}

impl Drop for GpuTexture {
    fn drop(&mut self) {
        // SAFETY: frames wait for their fence before a scene drops; null handles are ignored.
        unsafe {
            let d = &self.ctx.device;
            d.destroy_sampler(self.sampler, None);
            d.destroy_image_view(self.view, None);
            d.destroy_image(self.image, None);
        }
        if let Some(a) = self.allocation.take() {
            let _ = self.ctx.allocator().free(a);
        }
    }
}

/// What an upload keeps of its textures for the next one, by image identity (the scene's
/// `Arc<TextureImage>`, held here so that its address cannot be reused while cached) and
/// sampler: a camera, light or material change then binds the textures already on the GPU
/// instead of copying every texel again. Entries the last upload did not use are dropped, as
/// the mesh cache does, so the cache holds one scene. Uploaded textures are never written
/// again, so scenes share them (`Arc`) safely.
#[derive(Default)]
pub(crate) struct TextureCache {
    entries: Vec<CachedTexture>,
}

struct CachedTexture {
    image: Arc<TextureImage>,
    sampler: Sampler,
    gpu: Arc<GpuTexture>,
    used: bool,
}

impl TextureCache {
    /// Starts an upload: entries used from now on are kept by [`TextureCache::finish`].
    pub fn begin(&mut self) {
        self.entries.iter_mut().for_each(|e| e.used = false);
    }

    /// Drops the entries this upload did not use.
    pub fn finish(&mut self) {
        self.entries.retain(|e| e.used);
    }

    /// `image` with `sampler` on the GPU, uploaded now unless an earlier upload did.
    pub fn get(
        &mut self,
        ctx: &Arc<Context>,
        cb: vk::CommandBuffer,
        fence: vk::Fence,
        image: &Arc<TextureImage>,
        sampler: &Sampler,
    ) -> Result<Arc<GpuTexture>, RasterError> {
        let found = self
            .entries
            .iter_mut()
            .find(|e| Arc::ptr_eq(&e.image, image) && e.sampler == *sampler);
        if let Some(e) = found {
            e.used = true;
            return Ok(e.gpu.clone());
        }
        let gpu = Arc::new(GpuTexture::upload(ctx, cb, fence, image, sampler)?);
        self.entries.push(CachedTexture {
            image: image.clone(),
            sampler: *sampler,
            gpu: gpu.clone(),
            used: true,
        });
        Ok(gpu)
    }

    /// Textures held (for tests).
    pub fn len(&self) -> usize {
        self.entries.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::texture::MinFilter;

    #[test]
    fn non_mipmap_filters_sample_level_zero_only() {
        let s = Sampler {
            min_filter: MinFilter::Linear,
            ..Sampler::default()
        };
        assert_eq!(sampler_info(&s, 9).max_lod, 0.25);
        let s = Sampler {
            min_filter: MinFilter::LinearMipmapLinear,
            ..Sampler::default()
        };
        let info = sampler_info(&s, 9);
        assert_eq!(info.max_lod, 8.0);
        assert_eq!(info.mipmap_mode, vk::SamplerMipmapMode::LINEAR);
        assert_eq!(info.min_filter, vk::Filter::LINEAR);
    }
}
