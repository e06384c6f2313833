//! OpenGL rasterisation state a scene can set for the local renderer: face culling
//! (`GL_CULL_FACE`, `glCullFace`, `glFrontFace`) and what happens to normals before lighting
//! (`GL_NORMALIZE`, `GL_RESCALE_NORMAL`). The path tracer ignores all of it (docs/conventions.md).

use serde::{Deserialize, Serialize};

/// `glCullFace` with `GL_CULL_FACE` enabled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CullFace {
    Back,
    Front,
    FrontAndBack,
}

/// `glFrontFace`: which window-space winding is a front face (OpenGL's default:
/// counter-clockwise).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FrontFace {
    #[default]
    Ccw,
    Cw,
}
