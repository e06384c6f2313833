//! The window surface of the [`Presenter`](super::Presenter): a `VkSurfaceKHR` on the
//! renderer's instance, which was made with the window system's surface extensions
//! ([`Renderer::for_window`](super::Renderer::for_window)).

use std::sync::Arc;

use ash::vk;
use raw_window_handle::{RawDisplayHandle, RawWindowHandle};

use super::context::Context;
use super::error::{RasterError, VkContext};

/// The surface and the context it lives on; dropped after the swapchain (the last field of
/// [`Presenter`](super::Presenter)).
pub(super) struct Base {
    pub(super) ctx: Arc<Context>,
    pub(super) surface_loader: ash::khr::surface::Instance,
    pub(super) surface: vk::SurfaceKHR,
}

impl Drop for Base {
    fn drop(&mut self) {
        // SAFETY: the swapchain is gone (Presenter's Drop ran first); the context outlives
        // this (its Arc is released after).
        unsafe { self.surface_loader.destroy_surface(self.surface, None) };
    }
}

pub(super) fn create_base(
    ctx: &Arc<Context>,
    display: RawDisplayHandle,
    window: RawWindowHandle,
) -> Result<Base, RasterError> {
    if !ctx.presents {
        return Err(RasterError::Option(
            "this renderer's device was made without window support (Renderer::for_window)".into(),
        ));
    }
    let surface_loader = ash::khr::surface::Instance::new(&ctx.entry, &ctx.instance);
    // SAFETY: the handles come from a live winit window that outlives the presenter.
    let surface =
        unsafe { ash_window::create_surface(&ctx.entry, &ctx.instance, display, window, None) }
            .call("vkCreateSurfaceKHR")?;
    Ok(Base {
        ctx: ctx.clone(),
        surface_loader,
        surface,
    })
}
