//! `illum view`: a window that shows a scene through the local model (Vulkan, redrawn on every
//! change) and the path tracer (progressive, on a worker thread) side by side, with camera
//! controls, view modes, live edits of the lighting state, hot reload of the scene file and a
//! scripted mode for tests.
//!
//! Presentation is [`raster::Presenter`](crate::raster::Presenter), on the device of the same
//! [`Renderer`](crate::raster::Renderer) as `illum render`: the local view goes from the
//! renderer's image to the window's swapchain on the GPU (a blit, the legend's band copied
//! over it), the other views and display transforms are composed on the CPU and copied in.
//! winit opens the window (X11, whose libraries it loads at run time: the headless commands
//! need none).

mod app;
pub mod camera;
pub mod composite;
pub mod edit;
mod input;
pub mod panel;
mod pointer;
pub mod reload;
pub mod script;
pub mod state;
pub mod tracer;

use std::path::PathBuf;

pub use app::run;
pub use state::{ViewMode, ViewState};

use crate::image::ImageError;
use crate::raster::RasterError;
use crate::scene::SceneError;

/// How to start the viewer.
#[derive(Debug, Clone, Default)]
pub struct ViewOptions {
    /// The scene file; `None`: the built-in default scene (no hot reload).
    pub scene: Option<PathBuf>,
    /// Window size; `None`: the scene's image size.
    pub size: Option<(u32, u32)>,
    /// Events to carry out, then (at `quit`) exit.
    pub script: Option<PathBuf>,
    /// Vulkan device index or part of its name.
    pub device: Option<String>,
    /// Khronos validation layer (on in debug builds): its messages fail the run.
    pub validation: bool,
    /// Path tracer threads (default: every core but one).
    pub threads: Option<usize>,
    /// `--set PATH=VALUE` changes to the scene, applied at every (re)load.
    pub overrides: Vec<crate::scene::SceneOverride>,
}

#[derive(Debug, thiserror::Error)]
pub enum ViewError {
    #[error(
        "no display: neither DISPLAY nor WAYLAND_DISPLAY is set, so `illum view` cannot open a \
         window; `illum render SCENE` renders the same images into files"
    )]
    NoDisplay,
    #[error("cannot open a window: {0} (`illum render SCENE` renders into files without one)")]
    Window(String),
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error("local renderer (Vulkan): {0}")]
    Raster(#[from] RasterError),
    #[error(transparent)]
    Image(#[from] ImageError),
    #[error(transparent)]
    Save(#[from] crate::scene::SaveError),
    #[error("{}: {message}", path.display())]
    Script { path: PathBuf, message: String },
    #[error("script event {index} ({event}): {message}")]
    ScriptStep {
        index: usize,
        event: String,
        message: String,
    },
    #[error("watching {} for changes: {message}", path.display())]
    Watch { path: PathBuf, message: String },
}

/// True when a window system is reachable by name: `DISPLAY` (X11, or XWayland) or
/// `WAYLAND_DISPLAY` is set and not empty.
pub fn display_available() -> bool {
    ["DISPLAY", "WAYLAND_DISPLAY"]
        .iter()
        .any(|v| std::env::var_os(v).is_some_and(|s| !s.is_empty()))
}
