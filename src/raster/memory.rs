//! Buffers and images with memory from gpu-allocator. Each owns an `Arc<Context>` and frees
//! itself (view, image or buffer, then its memory) when dropped.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};

use super::context::Context;
use super::error::{RasterError, VkContext};

/// The allocator's error, with the size asked for when the device ran out of memory.
fn allocation_error(
    ctx: &Context,
    kind: &str,
    name: &str,
    size: u64,
    e: gpu_allocator::AllocationError,
) -> RasterError {
    match e {
        gpu_allocator::AllocationError::OutOfMemory => RasterError::OutOfMemory {
            what: format!("{kind} `{name}`"),
            requested: size,
            limit: None,
            device: ctx.info.name.clone(),
        },
        other => other.into(),
    }
}

pub(crate) struct Buffer {
    ctx: Arc<Context>,
    pub buffer: vk::Buffer,
    allocation: Option<Allocation>,
}

impl Buffer {
    /// A buffer of at least `size` bytes (0 is raised to 16: Vulkan has no empty buffers).
    pub fn new(
        ctx: &Arc<Context>,
        name: &str,
        size: u64,
        usage: vk::BufferUsageFlags,
        location: MemoryLocation,
    ) -> Result<Self, RasterError> {
        let size = size.max(16);
        let info = vk::BufferCreateInfo::default()
            .size(size)
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        // SAFETY: valid create info on a live device.
        let buffer = unsafe { ctx.device.create_buffer(&info, None) }.call("vkCreateBuffer")?;
        let requirements = unsafe { ctx.device.get_buffer_memory_requirements(buffer) };
        let allocation = ctx.allocator().allocate(&AllocationCreateDesc {
            name,
            requirements,
            location,
            linear: true,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        });
        let allocation = match allocation {
            Ok(a) => a,
            Err(e) => {
                unsafe { ctx.device.destroy_buffer(buffer, None) };
                return Err(allocation_error(ctx, "buffer", name, requirements.size, e));
            }
        };
        // SAFETY: the allocation was made for this buffer's requirements.
        let bound = unsafe {
            ctx.device
                .bind_buffer_memory(buffer, allocation.memory(), allocation.offset())
        };
        let this = Self {
            ctx: ctx.clone(),
            buffer,
            allocation: Some(allocation),
        };
        bound.call("vkBindBufferMemory")?;
        Ok(this)
    }

    /// A host-visible buffer holding `words` (`f32` or `u32` values as little-endian bytes).
    pub fn with_words(
        ctx: &Arc<Context>,
        name: &str,
        words: &[u32],
        usage: vk::BufferUsageFlags,
    ) -> Result<Self, RasterError> {
        let mut b = Self::new(
            ctx,
            name,
            words.len() as u64 * 4,
            usage,
            MemoryLocation::CpuToGpu,
        )?;
        let bytes = b.mapped_mut()?;
        for (dst, w) in bytes.chunks_exact_mut(4).zip(words) {
            dst.copy_from_slice(&w.to_ne_bytes());
        }
        b.sync_host(true)?;
        Ok(b)
    }

    /// For memory that is not host-coherent: flushes host writes (`to_device`) or invalidates
    /// the host's view before reading device writes. The whole memory block is synchronised
    /// (offset 0, `WHOLE_SIZE`), which needs no alignment to `nonCoherentAtomSize`.
    pub fn sync_host(&self, to_device: bool) -> Result<(), RasterError> {
        let Some(a) = self.allocation.as_ref() else {
            return Ok(());
        };
        if a.memory_properties()
            .contains(vk::MemoryPropertyFlags::HOST_COHERENT)
        {
            return Ok(());
        }
        // SAFETY: the memory is mapped by gpu-allocator for the allocation's lifetime.
        let range = [vk::MappedMemoryRange::default()
            .memory(unsafe { a.memory() })
            .offset(0)
            .size(vk::WHOLE_SIZE)];
        unsafe {
            if to_device {
                self.ctx.device.flush_mapped_memory_ranges(&range)
            } else {
                self.ctx.device.invalidate_mapped_memory_ranges(&range)
            }
        }
        .call("vkFlush/InvalidateMappedMemoryRanges")
    }

    fn not_mapped() -> RasterError {
        RasterError::Memory(gpu_allocator::AllocationError::Internal(
            "buffer memory is not host-visible".into(),
        ))
    }

    pub fn mapped(&self) -> Result<&[u8], RasterError> {
        self.allocation
            .as_ref()
            .and_then(|a| a.mapped_slice())
            .ok_or_else(Self::not_mapped)
    }

    pub fn mapped_mut(&mut self) -> Result<&mut [u8], RasterError> {
        self.allocation
            .as_mut()
            .and_then(|a| a.mapped_slice_mut())
            .ok_or_else(Self::not_mapped)
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        // SAFETY: the renderer waits for the queue before dropping resources.
        unsafe { self.ctx.device.destroy_buffer(self.buffer, None) };
        if let Some(a) = self.allocation.take() {
            let _ = self.ctx.allocator().free(a);
        }
    }
}

/// A 2D image with one view.
pub(crate) struct Image2d {
    ctx: Arc<Context>,
    pub image: vk::Image,
    pub view: vk::ImageView,
    allocation: Option<Allocation>,
}

impl Image2d {
    pub fn new(
        ctx: &Arc<Context>,
        name: &str,
        extent: vk::Extent2D,
        format: vk::Format,
        samples: vk::SampleCountFlags,
        usage: vk::ImageUsageFlags,
    ) -> Result<Self, RasterError> {
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(format)
            .extent(vk::Extent3D {
                width: extent.width,
                height: extent.height,
                depth: 1,
            })
            .mip_levels(1)
            .array_layers(1)
            .samples(samples)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: valid create info on a live device.
        let image = unsafe { ctx.device.create_image(&info, None) }.call("vkCreateImage")?;
        let requirements = unsafe { ctx.device.get_image_memory_requirements(image) };
        let allocation = ctx.allocator().allocate(&AllocationCreateDesc {
            name,
            requirements,
            location: MemoryLocation::GpuOnly,
            linear: false,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        });
        let mut this = Self {
            ctx: ctx.clone(),
            image,
            view: vk::ImageView::null(),
            allocation: None,
        };
        let allocation =
            allocation.map_err(|e| allocation_error(ctx, "image", name, requirements.size, e))?;
        // SAFETY: the allocation was made for this image's requirements.
        let bound = unsafe {
            ctx.device
                .bind_image_memory(image, allocation.memory(), allocation.offset())
        };
        this.allocation = Some(allocation);
        bound.call("vkBindImageMemory")?;
        let aspect = if format == vk::Format::D32_SFLOAT {
            vk::ImageAspectFlags::DEPTH
        } else {
            vk::ImageAspectFlags::COLOR
        };
        let view_info = vk::ImageViewCreateInfo::default()
            .image(image)
            .view_type(vk::ImageViewType::TYPE_2D)
            .format(format)
            .subresource_range(
                vk::ImageSubresourceRange::default()
                    .aspect_mask(aspect)
                    .level_count(1)
                    .layer_count(1),
            );
        this.view =
            unsafe { ctx.device.create_image_view(&view_info, None) }.call("vkCreateImageView")?;
        Ok(this)
    }
}

impl Drop for Image2d {
    fn drop(&mut self) {
        // SAFETY: the renderer waits for the queue before dropping resources; null handles
        // are ignored by Vulkan.
        unsafe {
            self.ctx.device.destroy_image_view(self.view, None);
            self.ctx.device.destroy_image(self.image, None);
        }
        if let Some(a) = self.allocation.take() {
            let _ = self.ctx.allocator().free(a);
        }
    }
}
