//! Render settings: image size and background, default shading, and each renderer's knobs.

use glam::Vec4;
use serde::{Deserialize, Serialize};

use super::color_material::ColorMaterial;
use super::object::{FlatSource, Shading};
use super::raster_state::{CullFace, FrontFace};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RenderSettings {
    pub width: u32,
    pub height: u32,
    /// Linear RGBA written where no surface is seen (both renderers).
    pub background: Vec4,
    /// Local model: shading of objects without their own override.
    pub shading: Shading,
    /// Local model: which colour a flat-shaded triangle shows.
    pub flat_source: FlatSource,
    /// Local model: `GL_CULL_FACE` with this `glCullFace` mode; `None` draws every face.
    pub cull_face: Option<CullFace>,
    /// Local model: `glFrontFace`, the winding of front faces (culling and two-sided lighting).
    pub front_face: FrontFace,
    /// Local model: `GL_NORMALIZE`. On by default in illum (OpenGL's default is off), so that
    /// scaled objects and unnormalised mesh normals light as intended.
    pub normalize: bool,
    /// Local model: `GL_RESCALE_NORMAL` (only matters with `normalize` off).
    pub rescale_normal: bool,
    /// Both renderers: `GL_COLOR_MATERIAL` with this `glColorMaterial`; `None` is off. Only
    /// meshes with vertex colours are affected.
    pub color_material: Option<ColorMaterial>,
    /// Path tracer: samples per pixel.
    pub samples_per_pixel: u32,
    /// Path tracer: longest path in segments from the camera (1 = emitters seen directly,
    /// 2 = direct lighting only).
    pub max_depth: u32,
    /// Path tracer: seed of every pixel's sample sequence.
    pub seed: u64,
    /// Path tracer: stop after this many seconds, if set.
    pub time_budget_s: Option<f64>,
    /// Path tracer: stop when the relative standard error of the image mean falls below this.
    pub target_error: Option<f64>,
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            width: 512,
            height: 512,
            background: Vec4::new(0.0, 0.0, 0.0, 1.0),
            shading: Shading::Gouraud,
            flat_source: FlatSource::LastVertex,
            cull_face: None,
            front_face: FrontFace::Ccw,
            normalize: true,
            rescale_normal: false,
            color_material: None,
            samples_per_pixel: 64,
            max_depth: 8,
            seed: 0,
            time_budget_s: None,
            target_error: None,
        }
    }
}

impl RenderSettings {
    pub fn aspect(&self) -> f32 {
        self.width as f32 / self.height as f32
    }
}
