//! The Vulkan context: loader, instance (with the Khronos validation layer and a messenger
//! that records its messages when asked), device choice, logical device, queue and memory
//! allocator. Destroyed in reverse order after `device_wait_idle`.
//!
//! Headless (every command but `illum view`) it enables no extension beyond the validation
//! layer's; for a window it adds the window system's surface extensions and
//! `VK_KHR_swapchain`, so the viewer's presenter shares the renderer's device.

use std::ffi::{CStr, c_char, c_void};
use std::mem::ManuallyDrop;
use std::sync::Mutex;

use ash::vk;
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};
use raw_window_handle::RawDisplayHandle;

use super::error::{RasterError, VkContext};
use super::lifetimes::{LayerClaim, claim_layer};

pub(super) const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";
/// SPIR-V 1.3 shaders need Vulkan 1.1.
pub(super) const NEEDED_API: u32 = vk::API_VERSION_1_1;

/// One Vulkan physical device, as `illum devices` lists it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DeviceInfo {
    pub index: usize,
    pub name: String,
    /// `discrete GPU`, `integrated GPU`, `virtual GPU`, `CPU` or `other`.
    pub kind: String,
    /// `major.minor.patch`.
    pub api_version: String,
    /// Whether it can run illum (graphics queue and Vulkan 1.1).
    pub usable: bool,
}

impl std::fmt::Display for DeviceInfo {
    /// One line of `illum devices`: `[0] llvmpipe (LLVM 15.0.6, 256 bits): CPU, Vulkan 1.3.230`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "[{}] {}: {}, Vulkan {}{}",
            self.index,
            self.name,
            self.kind,
            self.api_version,
            if self.usable { "" } else { " (not usable)" }
        )
    }
}

fn version_string(v: u32) -> String {
    format!(
        "{}.{}.{}",
        vk::api_version_major(v),
        vk::api_version_minor(v),
        vk::api_version_patch(v)
    )
}

fn kind_name(t: vk::PhysicalDeviceType) -> &'static str {
    match t {
        vk::PhysicalDeviceType::DISCRETE_GPU => "discrete GPU",
        vk::PhysicalDeviceType::INTEGRATED_GPU => "integrated GPU",
        vk::PhysicalDeviceType::VIRTUAL_GPU => "virtual GPU",
        vk::PhysicalDeviceType::CPU => "CPU",
        _ => "other",
    }
}

/// Preference when no device is named: real GPUs first, the CPU (lavapipe) last.
fn kind_rank(t: vk::PhysicalDeviceType) -> u32 {
    match t {
        vk::PhysicalDeviceType::DISCRETE_GPU => 0,
        vk::PhysicalDeviceType::INTEGRATED_GPU => 1,
        vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
        vk::PhysicalDeviceType::CPU => 3,
        _ => 4,
    }
}

/// Recorded validation messages; the messenger callback appends to it.
pub(crate) type MessageSink = Mutex<Vec<String>>;

unsafe extern "system" fn on_message(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    // General (loader) messages count only as errors; every validation warning counts.
    let counts = types.contains(vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION)
        || severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR);
    if counts && !data.is_null() && !user.is_null() {
        // SAFETY: `data` is valid for the call; `user` points at the context's boxed sink,
        // which outlives the messenger.
        let (message, sink) = unsafe {
            let p = (*data).p_message;
            let text = if p.is_null() {
                String::from("(no message)")
            } else {
                CStr::from_ptr(p).to_string_lossy().into_owned()
            };
            (text, &*(user as *const MessageSink))
        };
        if let Ok(mut messages) = sink.lock() {
            messages.push(format!("{severity:?}: {message}"));
        }
    }
    vk::FALSE
}

struct Messenger {
    loader: ash::ext::debug_utils::Instance,
    handle: vk::DebugUtilsMessengerEXT,
}

pub(crate) struct Context {
    pub(super) entry: ash::Entry,
    pub instance: ash::Instance,
    messenger: Option<Messenger>,
    messages: Box<MessageSink>,
    pub physical: vk::PhysicalDevice,
    pub device: ash::Device,
    pub queue: vk::Queue,
    pub queue_family: u32,
    pub info: DeviceInfo,
    pub allocator: ManuallyDrop<Mutex<Allocator>>,
    /// `subPixelPrecisionBits`: how finely the rasteriser snaps vertices (see
    /// `culled_clusters`).
    pub sub_pixel_bits: u32,
    /// Made with the surface and swapchain extensions (see [`Context::new`]).
    pub(super) presents: bool,
    /// Held while the validation layer is on; a field drops after `drop` has destroyed the
    /// device and instance.
    _layer_claim: Option<LayerClaim>,
}

pub(super) fn load_entry() -> Result<ash::Entry, RasterError> {
    // SAFETY: loading the system Vulkan loader; ash checks the entry points it needs.
    unsafe { ash::Entry::load() }.map_err(|e| RasterError::NoLoader(e.to_string()))
}

fn create_instance(
    entry: &ash::Entry,
    validation: bool,
    sink: &MessageSink,
    window_extensions: &[*const c_char],
) -> Result<(ash::Instance, bool), RasterError> {
    // SAFETY: plain queries on a loaded entry.
    let version = unsafe { entry.try_enumerate_instance_version() }
        .call("vkEnumerateInstanceVersion")?
        .unwrap_or(vk::API_VERSION_1_0);
    if version < NEEDED_API {
        return Err(RasterError::TooOld {
            what: "the Vulkan loader".into(),
            found: version_string(version),
            needed: version_string(NEEDED_API),
        });
    }
    let use_layer = validation && {
        // SAFETY: plain queries on a loaded entry.
        let layers = unsafe { entry.enumerate_instance_layer_properties() }
            .call("vkEnumerateInstanceLayerProperties")?;
        let exts = unsafe { entry.enumerate_instance_extension_properties(None) }
            .call("vkEnumerateInstanceExtensionProperties")?;
        layers
            .iter()
            .any(|l| l.layer_name_as_c_str() == Ok(VALIDATION_LAYER))
            && exts
                .iter()
                .any(|e| e.extension_name_as_c_str() == Ok(ash::ext::debug_utils::NAME))
    };
    let app = vk::ApplicationInfo::default()
        .application_name(c"illum")
        .engine_name(c"illum")
        .api_version(NEEDED_API);
    let layers = [VALIDATION_LAYER.as_ptr()];
    let mut extensions = window_extensions.to_vec();
    if use_layer {
        extensions.push(ash::ext::debug_utils::NAME.as_ptr());
    }
    let mut messenger_info = messenger_create_info(sink);
    let mut info = vk::InstanceCreateInfo::default()
        .application_info(&app)
        .enabled_extension_names(&extensions);
    if use_layer {
        info = info
            .enabled_layer_names(&layers)
            .push_next(&mut messenger_info);
    }
    // SAFETY: all pointers in `info` live until the call returns.
    let instance = match unsafe { entry.create_instance(&info, None) } {
        Ok(instance) => instance,
        // The loader's answer when it finds no driver (ICD) at all: no device, in effect.
        Err(vk::Result::ERROR_INCOMPATIBLE_DRIVER) => return Err(RasterError::NoDevice),
        // The window system's surface extensions come from the drivers: none offers them.
        Err(vk::Result::ERROR_EXTENSION_NOT_PRESENT) if !window_extensions.is_empty() => {
            return Err(RasterError::NoDevice);
        }
        Err(result) => {
            return Err(RasterError::Vulkan {
                call: "vkCreateInstance",
                result,
            });
        }
    };
    Ok((instance, use_layer))
}

pub(super) fn messenger_create_info(
    sink: &MessageSink,
) -> vk::DebugUtilsMessengerCreateInfoEXT<'static> {
    vk::DebugUtilsMessengerCreateInfoEXT::default()
        .message_severity(
            vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
        )
        .message_type(
            vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
        )
        .pfn_user_callback(Some(on_message))
        .user_data(sink as *const MessageSink as *mut c_void)
}

pub(super) struct Candidate {
    pub(super) physical: vk::PhysicalDevice,
    pub(super) info: DeviceInfo,
    pub(super) rank: u32,
    pub(super) queue_family: Option<u32>,
}

pub(super) fn candidates(instance: &ash::Instance) -> Result<Vec<Candidate>, RasterError> {
    // SAFETY: queries on a live instance.
    let physicals =
        unsafe { instance.enumerate_physical_devices() }.call("vkEnumeratePhysicalDevices")?;
    Ok(physicals
        .into_iter()
        .enumerate()
        .map(|(index, physical)| {
            let props = unsafe { instance.get_physical_device_properties(physical) };
            let families =
                unsafe { instance.get_physical_device_queue_family_properties(physical) };
            let queue_family = families
                .iter()
                .position(|f| f.queue_flags.contains(vk::QueueFlags::GRAPHICS))
                .map(|i| i as u32);
            let name = props
                .device_name_as_c_str()
                .map(|c| c.to_string_lossy().into_owned())
                .unwrap_or_else(|_| format!("device {index}"));
            Candidate {
                physical,
                rank: kind_rank(props.device_type),
                queue_family,
                info: DeviceInfo {
                    index,
                    name,
                    kind: kind_name(props.device_type).into(),
                    api_version: version_string(props.api_version),
                    usable: queue_family.is_some() && props.api_version >= NEEDED_API,
                },
            }
        })
        .collect())
}

/// True when the Vulkan loader is present and offers the Khronos validation layer.
pub fn validation_layer_installed() -> bool {
    let Ok(entry) = load_entry() else {
        return false;
    };
    // SAFETY: a plain query on a loaded entry.
    unsafe { entry.enumerate_instance_layer_properties() }
        .map(|layers| {
            layers
                .iter()
                .any(|l| l.layer_name_as_c_str() == Ok(VALIDATION_LAYER))
        })
        .unwrap_or(false)
}

/// Lists the Vulkan devices of this machine.
pub fn devices() -> Result<Vec<DeviceInfo>, RasterError> {
    let entry = load_entry()?;
    let sink = MessageSink::default();
    let (instance, _) = create_instance(&entry, false, &sink, &[])?;
    let list = candidates(&instance).map(|c| c.into_iter().map(|c| c.info).collect());
    // SAFETY: nothing else uses the instance.
    unsafe { instance.destroy_instance(None) };
    list
}

/// Picks a device: `wanted` is an index or a case-insensitive part of the name; without it the
/// best-ranked usable device (a real GPU over lavapipe).
pub(super) fn choose(all: Vec<Candidate>, wanted: Option<&str>) -> Result<Candidate, RasterError> {
    if all.is_empty() {
        return Err(RasterError::NoDevice);
    }
    let available = all
        .iter()
        .map(|c| format!("[{}] {}", c.info.index, c.info.name))
        .collect::<Vec<_>>()
        .join(", ");
    let chosen = match wanted {
        Some(w) => {
            let lower = w.to_lowercase();
            let found = match w.parse::<usize>() {
                Ok(i) => all.into_iter().find(|c| c.info.index == i),
                Err(_) => all
                    .into_iter()
                    .find(|c| c.info.name.to_lowercase().contains(&lower)),
            };
            found.ok_or_else(|| RasterError::DeviceNotFound {
                wanted: w.into(),
                available,
            })?
        }
        None => {
            let mut usable: Vec<Candidate> = all.into_iter().filter(|c| c.info.usable).collect();
            usable.sort_by_key(|c| (c.rank, c.info.index));
            usable.into_iter().next().ok_or(RasterError::NoDevice)?
        }
    };
    if chosen.queue_family.is_none() {
        return Err(RasterError::NoDevice);
    }
    if !chosen.info.usable {
        return Err(RasterError::TooOld {
            what: chosen.info.name,
            found: chosen.info.api_version,
            needed: version_string(NEEDED_API),
        });
    }
    Ok(chosen)
}

impl Context {
    /// A context on device `wanted` (see [`choose`]); with `window`, one that can also
    /// present to that display's windows (surface extensions, `VK_KHR_swapchain`).
    pub fn new(
        wanted: Option<&str>,
        validation: bool,
        window: Option<RawDisplayHandle>,
    ) -> Result<Self, RasterError> {
        let entry = load_entry()?;
        let messages = Box::<MessageSink>::default();
        let window_extensions = match window {
            Some(display) => ash_window::enumerate_required_extensions(display)
                .call("vkEnumerateInstanceExtensionProperties (window surface)")?
                .to_vec(),
            None => Vec::new(),
        };
        // Taken before the instance exists and kept for the context's life (see `lifetimes`).
        let claim = validation.then(claim_layer);
        let (instance, layer_on) =
            create_instance(&entry, validation, &messages, &window_extensions)?;
        let layer_claim = if layer_on { claim } else { None };
        // From here on, failures must destroy what exists: build a partial context.
        let messenger = if layer_on {
            let loader = ash::ext::debug_utils::Instance::new(&entry, &instance);
            let info = messenger_create_info(&messages);
            // SAFETY: valid create info; the sink outlives the messenger (see Drop).
            match unsafe { loader.create_debug_utils_messenger(&info, None) } {
                Ok(handle) => Some(Messenger { loader, handle }),
                Err(e) => {
                    unsafe { instance.destroy_instance(None) };
                    return Err(RasterError::Vulkan {
                        call: "vkCreateDebugUtilsMessengerEXT",
                        result: e,
                    });
                }
            }
        } else {
            None
        };
        let destroy_instance = |messenger: &Option<Messenger>| unsafe {
            if let Some(m) = messenger {
                m.loader.destroy_debug_utils_messenger(m.handle, None);
            }
            instance.destroy_instance(None);
        };
        let chosen = match candidates(&instance).and_then(|c| choose(c, wanted)) {
            Ok(c) => c,
            Err(e) => {
                destroy_instance(&messenger);
                return Err(e);
            }
        };
        let queue_family = chosen.queue_family.expect("checked by choose");
        let priorities = [1.0f32];
        let queues = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(queue_family)
            .queue_priorities(&priorities)];
        let swapchain = [ash::khr::swapchain::NAME.as_ptr()];
        let device_extensions: &[*const c_char] = if window.is_some() { &swapchain } else { &[] };
        let device_info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queues)
            .enabled_extension_names(device_extensions);
        // SAFETY: valid create info for a physical device of this instance.
        let device = match unsafe { instance.create_device(chosen.physical, &device_info, None) } {
            Ok(d) => d,
            Err(e) => {
                destroy_instance(&messenger);
                if e == vk::Result::ERROR_EXTENSION_NOT_PRESENT && window.is_some() {
                    return Err(RasterError::Option(format!(
                        "`{}` cannot present to windows (no VK_KHR_swapchain)",
                        chosen.info.name
                    )));
                }
                return Err(RasterError::Vulkan {
                    call: "vkCreateDevice",
                    result: e,
                });
            }
        };
        let queue = unsafe { device.get_device_queue(queue_family, 0) };
        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.clone(),
            device: device.clone(),
            physical_device: chosen.physical,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        });
        let allocator = match allocator {
            Ok(a) => a,
            Err(e) => {
                unsafe { device.destroy_device(None) };
                destroy_instance(&messenger);
                return Err(e.into());
            }
        };
        // SAFETY: a physical device of this instance.
        let sub_pixel_bits = unsafe { instance.get_physical_device_properties(chosen.physical) }
            .limits
            .sub_pixel_precision_bits;
        log::info!(
            "Vulkan device [{}] {} ({}, Vulkan {}), validation {}",
            chosen.info.index,
            chosen.info.name,
            chosen.info.kind,
            chosen.info.api_version,
            if layer_on { "on" } else { "off" }
        );
        Ok(Self {
            entry,
            instance,
            messenger,
            messages,
            physical: chosen.physical,
            device,
            queue,
            queue_family,
            info: chosen.info,
            allocator: ManuallyDrop::new(Mutex::new(allocator)),
            sub_pixel_bits,
            presents: window.is_some(),
            _layer_claim: layer_claim,
        })
    }

    /// True when the validation layer is on and recording.
    pub fn validating(&self) -> bool {
        self.messenger.is_some()
    }

    /// Takes the validation messages recorded so far.
    pub fn take_messages(&self) -> Vec<String> {
        self.messages
            .lock()
            .map(|mut m| std::mem::take(&mut *m))
            .unwrap_or_default()
    }

    pub fn allocator(&self) -> std::sync::MutexGuard<'_, Allocator> {
        // A poisoned lock only means another thread panicked mid-allocation; the allocator's
        // own state is still consistent enough to free memory.
        self.allocator.lock().unwrap_or_else(|p| p.into_inner())
    }
}

impl Drop for Context {
    fn drop(&mut self) {
        // SAFETY: every other Vulkan object (buffers, pipelines, ...) holds an `Arc<Context>`,
        // so they are gone; destroy in reverse creation order.
        unsafe {
            let _ = self.device.device_wait_idle();
            ManuallyDrop::drop(&mut self.allocator);
            self.device.destroy_device(None);
            if let Some(m) = self.messenger.take() {
                m.loader.destroy_debug_utils_messenger(m.handle, None);
            }
            self.instance.destroy_instance(None);
        }
    }
}

#[cfg(test)]
#[path = "context_tests.rs"]
mod tests;
