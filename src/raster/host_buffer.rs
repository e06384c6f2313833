//! A mapped, host-visible and coherent buffer of the presenter's device: the frame's upload
//! (`TRANSFER_SRC`) and a window capture's read back (`TRANSFER_DST`).

use ash::vk;

use super::error::{RasterError, VkContext};

pub(super) struct HostBuffer {
    pub(super) buffer: vk::Buffer,
    memory: vk::DeviceMemory,
    pub(super) mapped: *mut u8,
    pub(super) size: u64,
}

impl HostBuffer {
    pub(super) fn new(
        instance: &ash::Instance,
        physical: vk::PhysicalDevice,
        d: &ash::Device,
        size: u64,
        usage: vk::BufferUsageFlags,
        device_name: &str,
    ) -> Result<HostBuffer, RasterError> {
        // SAFETY: valid create infos; the memory type is host-visible and coherent.
        unsafe {
            let buffer = d
                .create_buffer(
                    &vk::BufferCreateInfo::default().size(size).usage(usage),
                    None,
                )
                .call("vkCreateBuffer (frame)")?;
            let needs = d.get_buffer_memory_requirements(buffer);
            let props = instance.get_physical_device_memory_properties(physical);
            let wanted =
                vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT;
            let Some(type_index) = (0..props.memory_type_count).find(|&i| {
                needs.memory_type_bits & (1 << i) != 0
                    && props.memory_types[i as usize]
                        .property_flags
                        .contains(wanted)
            }) else {
                d.destroy_buffer(buffer, None);
                return Err(RasterError::Option(format!(
                    "`{device_name}` has no host-visible coherent memory for frames"
                )));
            };
            let memory = match d.allocate_memory(
                &vk::MemoryAllocateInfo::default()
                    .allocation_size(needs.size)
                    .memory_type_index(type_index),
                None,
            ) {
                Ok(m) => m,
                Err(_) => {
                    d.destroy_buffer(buffer, None);
                    return Err(RasterError::OutOfMemory {
                        what: "the window's frame buffer".into(),
                        requested: needs.size,
                        limit: None,
                        device: device_name.to_owned(),
                    });
                }
            };
            let mapped = d
                .bind_buffer_memory(buffer, memory, 0)
                .and_then(|_| d.map_memory(memory, 0, size, vk::MemoryMapFlags::empty()));
            let mapped = match mapped {
                Ok(p) => p as *mut u8,
                Err(result) => {
                    d.destroy_buffer(buffer, None);
                    d.free_memory(memory, None);
                    return Err(RasterError::Vulkan {
                        call: "vkMapMemory (frame)",
                        result,
                    });
                }
            };
            Ok(HostBuffer {
                buffer,
                memory,
                mapped,
                size,
            })
        }
    }

    /// Frees the buffer; no command may still use it (the caller waited for its fence).
    pub(super) fn destroy(self, d: &ash::Device) {
        // SAFETY: as documented: nothing uses the buffer any more.
        unsafe {
            d.destroy_buffer(self.buffer, None);
            d.free_memory(self.memory, None);
        }
    }
}

/// Swaps bytes 0 and 2 of each 4-byte pixel while copying (RGBA <-> BGRA).
pub(super) fn copy_swapping_red_blue(dst: &mut [u8], src: &[u8]) {
    use rayon::prelude::*;
    dst.par_chunks_exact_mut(4)
        .zip(src.par_chunks_exact(4))
        .with_min_len(4096)
        .for_each(|(o, i)| {
            let v = u32::from_le_bytes([i[0], i[1], i[2], i[3]]);
            let v = (v & 0xFF00_FF00) | ((v & 0xFF) << 16) | ((v >> 16) & 0xFF);
            o.copy_from_slice(&v.to_le_bytes());
        });
}
