//! The instance and window surface of the [`Presenter`](super::Presenter): its own Vulkan
//! instance with the surface extensions the window system needs (and the validation layer on
//! request), and the `VkSurfaceKHR` of the window.

use std::ffi::c_char;

use ash::vk;
use raw_window_handle::{RawDisplayHandle, RawWindowHandle};

use super::context::{
    MessageSink, NEEDED_API, VALIDATION_LAYER, load_entry, messenger_create_info,
};
use super::error::{RasterError, VkContext};

/// Instance-level objects; dropped after the device-level ones (the last field of
/// [`Presenter`]).
pub(super) struct Base {
    pub(super) _entry: ash::Entry,
    pub(super) instance: ash::Instance,
    debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    pub(super) messages: Box<MessageSink>,
    pub(super) surface_loader: ash::khr::surface::Instance,
    pub(super) surface: vk::SurfaceKHR,
}

impl Drop for Base {
    fn drop(&mut self) {
        // SAFETY: the device and swapchain are gone (Presenter's Drop ran first).
        unsafe {
            self.surface_loader.destroy_surface(self.surface, None);
            if let Some((loader, handle)) = self.debug.take() {
                loader.destroy_debug_utils_messenger(handle, None);
            }
            self.instance.destroy_instance(None);
        }
    }
}

pub(super) fn create_base(
    display: RawDisplayHandle,
    window: RawWindowHandle,
    validation: bool,
) -> Result<Base, RasterError> {
    let entry = load_entry()?;
    let mut extensions: Vec<*const c_char> = ash_window::enumerate_required_extensions(display)
        .call("vkEnumerateInstanceExtensionProperties (window surface)")?
        .to_vec();
    // SAFETY: plain query on a loaded entry.
    let use_layer = validation
        && unsafe { entry.enumerate_instance_layer_properties() }
            .call("vkEnumerateInstanceLayerProperties")?
            .iter()
            .any(|l| l.layer_name_as_c_str() == Ok(VALIDATION_LAYER));
    if use_layer {
        extensions.push(ash::ext::debug_utils::NAME.as_ptr());
    }
    let layers = [VALIDATION_LAYER.as_ptr()];
    let app = vk::ApplicationInfo::default()
        .application_name(c"illum view")
        .engine_name(c"illum")
        .api_version(NEEDED_API);
    let mut info = vk::InstanceCreateInfo::default()
        .application_info(&app)
        .enabled_extension_names(&extensions);
    if use_layer {
        info = info.enabled_layer_names(&layers);
    }
    // SAFETY: every pointer in `info` lives until the call returns.
    let instance = match unsafe { entry.create_instance(&info, None) } {
        Ok(i) => i,
        Err(vk::Result::ERROR_INCOMPATIBLE_DRIVER) => return Err(RasterError::NoDevice),
        Err(result) => {
            return Err(RasterError::Vulkan {
                call: "vkCreateInstance (window)",
                result,
            });
        }
    };
    let messages = Box::<MessageSink>::default();
    let debug = if use_layer {
        let loader = ash::ext::debug_utils::Instance::new(&entry, &instance);
        let info = messenger_create_info(&messages);
        // SAFETY: valid create info; the boxed sink outlives the messenger (Base's Drop).
        unsafe { loader.create_debug_utils_messenger(&info, None) }
            .ok()
            .map(|h| (loader, h))
    } else {
        None
    };
    let surface_loader = ash::khr::surface::Instance::new(&entry, &instance);
    let mut base = Base {
        _entry: entry,
        instance,
        debug,
        messages,
        surface_loader,
        surface: vk::SurfaceKHR::null(),
    };
    // SAFETY: the handles come from a live winit window that outlives the presenter.
    base.surface =
        unsafe { ash_window::create_surface(&base._entry, &base.instance, display, window, None) }
            .call("vkCreateSurfaceKHR")?;
    Ok(base)
}
