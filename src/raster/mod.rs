//! OpenGL's fixed-function local lighting on Vulkan (ash), headless: the only module that
//! touches `ash`.
//!
//! A [`Scene`] is uploaded once into a [`GpuScene`] (enabled lights in eye space in a storage
//! buffer, per-object matrices and materials, vertices and indices), drawn into an offscreen
//! colour (16-bit UNORM when clamped, RGBA32F for HDR) + D32 target (optionally
//! multisampled), copied into a host-visible buffer and read back into an
//! [`Image`] with row 0 at the top. Shaders are GLSL 450
//! compiled by `build.rs` with naga into one variant per feature set; [`Variant::select`]
//! picks the smallest one a scene needs.
//!
//! Conventions (the same as OpenGL's, checked against Mesa's fixed-function renders):
//! * the GL projection is used unchanged, followed by a fixed clip-space correction (y flip,
//!   z from [-1, 1] to [0, 1]), so images, depth values and window-space winding match GL's;
//! * front faces wind counter-clockwise in the window; two-sided lighting picks the back
//!   material and the negated normal by that winding (`gl_FrontFacing`);
//! * Gouraud: lighting per vertex, clamped per vertex *before* interpolation when clamping,
//!   as OpenGL does; flat: one colour per triangle from the last vertex (GL's provoking
//!   vertex, by reordering each triangle's indices to `(c, a, b)`), the first vertex, or lit
//!   once at the centroid with the face normal ([`FlatSource`](crate::scene::FlatSource));
//!   phong: normals interpolated, lighting per pixel, clamped per pixel;
//! * with clamping off (HDR) colours are left as computed, except that sums beyond 1e30 are
//!   held there (so no Inf can reach an image, even after interpolation).
//!
//! In debug builds (and so in tests) the Khronos validation layer is enabled when installed,
//! and any message it reports makes the frame fail with [`RasterError::Validation`].

mod budget;
mod cluster_lights;
mod commands;
mod cone;
mod context;
mod cull;
mod cull_state;
mod culled_clusters;
mod cutout;
mod draw_spans;
mod error;
mod format;
mod gpu_scene;
mod host_buffer;
mod lifetimes;
mod light_reach;
mod memory;
mod mesh_cache;
mod overlay_ui;
mod pipeline;
mod prelit;
mod present;
mod present_record;
mod present_surface;
mod readback;
mod renderer;
mod swapchain;
mod target;
mod texture;
pub mod variant;
mod vertex_order;
mod vertex_words;

pub use cluster_lights::LightDraw;
pub use context::{DeviceInfo, devices, validation_layer_installed};
pub use cull::HiddenFaces;
pub use error::RasterError;
pub use format::ColorFormat;
pub use gpu_scene::{GpuScene, gl_to_vulkan_clip, pack_lights};
pub use overlay_ui::UiFrame;
pub use present::{Frame, Patch, Presenter};
pub use renderer::{InFlight, Region, Renderer};
pub use variant::Variant;

use std::time::{Duration, Instant};

use crate::image::{Image, Rendered};
use crate::scene::Scene;

/// How to render. Image size, background, shading and flat source come from `scene.settings`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RasterOptions {
    /// Device index or part of its name (`illum devices` lists them); `None`: a real GPU when
    /// present, else lavapipe.
    pub device: Option<String>,
    /// Samples per pixel: 1 (off), 4 or 8 where the device allows.
    pub msaa: u32,
    /// Clamp colours to [0, 1] as OpenGL does (the default, for PNG); off keeps HDR values
    /// (for EXR).
    pub clamp: bool,
    /// Also return AOV layers (eye/world position, normal, depth, object); needs `msaa = 1`.
    pub aovs: bool,
    /// Enable the Khronos validation layer when installed; its messages fail the frame.
    pub validation: bool,
    /// Use the variant with spot, attenuation and specular code even where the scene needs
    /// none (for benchmarks and tests of the feature skips).
    pub all_features: bool,
    /// Colour attachment format: `Auto` (the default: 16-bit UNORM when clamping, RGBA32F for
    /// HDR), RGBA32F, or 16/8-bit UNORM for clamped output (faster on lavapipe).
    pub color_format: ColorFormat,
    /// Cull the faces of closed meshes that the mesh itself hides (see [`HiddenFaces`]): the
    /// image does not change, lavapipe draws about half the triangles. Off draws everything.
    pub cull_hidden_faces: bool,
    /// Leave out of the draw each cluster of 64 triangles that the rasteriser would cull whole
    /// (every triangle of the culled winding by a margin beyond its sub-pixel snapping and
    /// rounding), and the compute lighting of the vertices only those use: the image does not
    /// change, lavapipe never sees those triangles. Off gives the rasteriser every triangle.
    pub cull_clusters: bool,
    /// Light each object only with the lights that can reach it (a spotlight whose cone
    /// misses the object's bounding sphere adds exactly 0), and a Phong object's clusters of
    /// triangles only with the lights that can reach some pixel of them (also leaving out a
    /// light without ambient that is behind every face of a cluster): the image does not
    /// change, many such lights then cost nothing. Off evaluates every light everywhere.
    pub cull_lights: bool,
    /// Gouraud lighting in a compute pass before the draw, for meshes big enough to gain (the
    /// image does not change; lavapipe runs a dispatch on all its threads and the vertex
    /// stage on one): `None` decides by mesh size, `Some(true)` wherever the object's
    /// variant allows, `Some(false)` never.
    pub compute_lighting: Option<bool>,
}

impl RasterOptions {
    /// True when the colour format cannot hold HDR values, so `clamp` must be on.
    pub fn clamp_required(&self) -> bool {
        !self.color_format.is_hdr()
    }
}

impl Default for RasterOptions {
    fn default() -> Self {
        Self {
            device: None,
            msaa: 1,
            clamp: true,
            aovs: false,
            validation: cfg!(debug_assertions),
            all_features: false,
            color_format: ColorFormat::Auto,
            cull_hidden_faces: true,
            cull_clusters: true,
            cull_lights: true,
            compute_lighting: None,
        }
    }
}

/// What [`render`] returns: the image (and AOV layers when asked for) and how it was made,
/// shaped as the path tracer's [`GlobalRender`](crate::trace::GlobalRender) is.
#[derive(Debug, Clone)]
pub struct LocalRender {
    pub rendered: Rendered,
    pub stats: LocalStats,
}

/// How a local render went.
#[derive(Debug, Clone)]
pub struct LocalStats {
    /// The Vulkan device that drew it (`llvmpipe (…)` for lavapipe).
    pub device: String,
    /// Triangles drawn (after tessellation; before culling of hidden faces).
    pub triangles: usize,
    /// Wall time of the whole render: device setup, upload, draw and read-back.
    pub time: Duration,
}

impl AsRef<Rendered> for LocalRender {
    fn as_ref(&self) -> &Rendered {
        &self.rendered
    }
}

impl AsRef<Image> for LocalRender {
    fn as_ref(&self) -> &Image {
        &self.rendered.color
    }
}

/// Renders `scene` once: creates a renderer, uploads, draws and reads back. To draw many frames
/// of one scene, keep a [`Renderer`] and a [`GpuScene`] instead.
pub fn render(scene: &Scene, opts: &RasterOptions) -> Result<LocalRender, RasterError> {
    let start = Instant::now();
    let mut renderer = Renderer::new(opts)?;
    let gpu = renderer.upload(scene)?;
    let mut local = renderer.render(&gpu)?;
    local.stats.time = start.elapsed();
    Ok(local)
}
