//! The light model: OpenGL's `glLightModel*` state and `GL_LIGHTING`, plus the choice of
//! specular formula.

use glam::Vec3;
use serde::{Deserialize, Serialize};

/// Which vector the specular term measures against.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SpecularModel {
    /// OpenGL's half vector: `max(n·h, 0)^s` with `h = normalize(L + V)`.
    #[default]
    Blinn,
    /// The notes' reflected vector: `max(r·v, 0)^s` with `r = reflect(-L, n)`.
    Phong,
}

/// `GL_LIGHT_MODEL_COLOR_CONTROL`: whether the specular sum is added before or after texturing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ColorControl {
    /// `GL_SINGLE_COLOR` (OpenGL's default): one lit colour, which the texture then modulates.
    #[default]
    SingleColor,
    /// `GL_SEPARATE_SPECULAR_COLOR`: the specular sum is kept apart and added after texturing.
    SeparateSpecularColor,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LightModel {
    /// `GL_LIGHT_MODEL_AMBIENT`, default 0.2.
    pub ambient: Vec3,
    /// `GL_LIGHT_MODEL_LOCAL_VIEWER`: view vector towards the eye instead of (0,0,1).
    pub local_viewer: bool,
    /// `GL_LIGHT_MODEL_TWO_SIDE`: back faces use the back material and the negated normal.
    pub two_sided: bool,
    pub specular_model: SpecularModel,
    /// `GL_LIGHTING`: when off, surfaces show their front diffuse colour unlit.
    pub lighting: bool,
    /// Only textured surfaces tell the two apart.
    pub color_control: ColorControl,
}

impl Default for LightModel {
    fn default() -> Self {
        Self {
            ambient: Vec3::splat(0.2),
            local_viewer: false,
            two_sided: false,
            specular_model: SpecularModel::Blinn,
            lighting: true,
            color_control: ColorControl::SingleColor,
        }
    }
}
