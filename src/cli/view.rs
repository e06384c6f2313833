//! `illum view`: open the interactive viewer (see `illum::view`).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use illum::view::{self, ViewError, ViewOptions};

use super::scene_flags::SetFlags;
use super::values;

#[derive(Debug, Args)]
pub struct ViewArgs {
    /// Scene file: .toml, .obj (+ .mtl), .gltf or .glb; without it the built-in scene.
    /// Edits to the file (or its OBJ/MTL) reload it while the window is open.
    pub scene: Option<PathBuf>,
    // Applied at every reload too.
    #[command(flatten)]
    pub set: SetFlags,
    /// Carry out the events of this TOML file (orbit, set shininess, switch view, screenshot,
    /// quit, ...; see docs/viewer.md), then exit at `quit`.
    #[arg(long)]
    pub script: Option<PathBuf>,
    /// Window width (default: the scene's image width).
    #[arg(long, value_parser = values::image_side())]
    pub width: Option<u32>,
    /// Window height (default: the scene's image height).
    #[arg(long, value_parser = values::image_side())]
    pub height: Option<u32>,
    /// Vulkan device index or part of its name (see `illum devices`).
    #[arg(long)]
    pub device: Option<String>,
    /// Enable the Khronos validation layer (on by default in debug builds).
    #[arg(long)]
    pub validate: bool,
    /// Path tracer worker threads (default: every core but one).
    #[arg(long, value_parser = values::threads())]
    pub threads: Option<usize>,
}

pub fn view(args: &ViewArgs) -> anyhow::Result<ExitCode> {
    let size = match (args.width, args.height) {
        (None, None) => {
            if !args.set.set.is_empty() {
                // A bad --set is a usage error before any window opens.
                args.set.load(Some("view"), args.scene.as_deref())?;
            }
            None
        }
        (w, h) => {
            // One side alone keeps the scene's aspect ratio, as in `illum render`.
            let mut scene = args.set.load(Some("view"), args.scene.as_deref())?;
            values::apply_size("view", &mut scene, w, h)?;
            Some((scene.settings.width, scene.settings.height))
        }
    };
    let opts = ViewOptions {
        scene: args.scene.clone(),
        size,
        script: args.script.clone(),
        device: args.device.clone(),
        validation: args.validate || cfg!(debug_assertions),
        threads: args.threads,
        overrides: args.set.set.clone(),
    };
    match view::run(opts) {
        Ok(()) => Ok(ExitCode::SUCCESS),
        // The renderer's own error, so that a machine without Vulkan gets the usual hint.
        Err(ViewError::Raster(e)) => Err(anyhow::Error::from(e).context("local renderer (Vulkan)")),
        Err(e) => Err(e.into()),
    }
}
