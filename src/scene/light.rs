//! Lights: OpenGL's `glLight*` state, one struct for point, directional and spot lights.
//!
//! A light's kind follows from its homogeneous position, as in OpenGL: `w = 0` is a directional
//! light shining *from* direction `xyz`, `w ≠ 0` a point light at `xyz / w`. A spot is a point
//! light whose cutoff is not 180°; as in OpenGL 2.1 §2.14.1 (and Mesa), a directional light's
//! cone applies too, to its one direction. Positions and spot directions are given either in world space
//! (fixed in the scene) or in eye space (fixed to the camera: the miner's lamp of the notes).

use glam::{Mat3, Mat4, Vec3, Vec4};
use serde::{Deserialize, Serialize};

/// Where a light's position and spot direction are given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LightSpace {
    /// World coordinates: the light stays put when the camera moves (`glLightfv` after `gluLookAt`).
    #[default]
    World,
    /// Eye coordinates: the light moves with the camera (`glLightfv` with an identity modelview).
    Eye,
}

/// Distance attenuation `1 / (constant + linear·d + quadratic·d²)`; ignored for directional lights.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Attenuation {
    pub constant: f32,
    pub linear: f32,
    pub quadratic: f32,
}

impl Default for Attenuation {
    fn default() -> Self {
        Self {
            constant: 1.0,
            linear: 0.0,
            quadratic: 0.0,
        }
    }
}

impl Attenuation {
    /// True when the factor is 1 at every distance (OpenGL's default).
    pub fn is_none(&self) -> bool {
        self.constant == 1.0 && self.linear == 0.0 && self.quadratic == 0.0
    }

    /// The attenuation factor at distance `d`.
    pub fn factor(&self, d: f32) -> f32 {
        1.0 / (self.constant + self.linear * d + self.quadratic * d * d)
    }
}

/// How a spot's intensity falls off inside its cone.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub enum SpotFalloff {
    /// OpenGL 2.1's `(cos θ)^exponent` inside the cutoff (`GL_SPOT_EXPONENT`), 0 outside.
    #[default]
    Exponent,
    /// KHR_lights_punctual's smooth cone (an extension beyond OpenGL 2.1): `t²` with
    /// `t = clamp((cos θ − cos cutoff) / (cos inner − cos cutoff), 0, 1)`; the cutoff is glTF's
    /// outer cone angle, `inner_deg` its inner one (`0 ≤ inner < cutoff ≤ 90`).
    Smooth { inner_deg: f32 },
}

/// Spot cone: `GL_SPOT_DIRECTION`, `GL_SPOT_CUTOFF` (degrees; 180 = no spot) and
/// `GL_SPOT_EXPONENT`, or glTF's smooth falloff instead of the exponent.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Spot {
    pub direction: Vec3,
    pub cutoff_deg: f32,
    /// OpenGL's exponent; only for [`SpotFalloff::Exponent`] (0 otherwise).
    pub exponent: f32,
    pub falloff: SpotFalloff,
}

impl Default for Spot {
    fn default() -> Self {
        Self {
            direction: Vec3::new(0.0, 0.0, -1.0),
            cutoff_deg: 180.0,
            exponent: 0.0,
            falloff: SpotFalloff::Exponent,
        }
    }
}

impl Spot {
    /// True when the cone restricts the light (cutoff other than 180°).
    pub fn is_spot(&self) -> bool {
        self.cutoff_deg != 180.0
    }

    /// The smooth falloff's `(cos cutoff, 1 / (cos inner − cos cutoff))`, computed in f64, for
    /// the renderers' `t = (cos θ − cos cutoff) · scale`; `None` for OpenGL's exponent.
    pub fn smooth_cone(&self) -> Option<(f64, f64)> {
        match self.falloff {
            SpotFalloff::Exponent => None,
            SpotFalloff::Smooth { inner_deg } => {
                let cos_out = (self.cutoff_deg as f64).to_radians().cos();
                let cos_in = (inner_deg as f64).to_radians().cos();
                Some((cos_out, 1.0 / (cos_in - cos_out)))
            }
        }
    }
}

/// One light, with OpenGL 2.1's defaults for `GL_LIGHT1..7` (black diffuse and specular);
/// use [`Light::gl_light0`] for `GL_LIGHT0`'s white ones.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Light {
    pub name: Option<String>,
    pub enabled: bool,
    pub ambient: Vec3,
    pub diffuse: Vec3,
    pub specular: Vec3,
    /// Homogeneous position: `w = 0` directional (direction towards the light), else a point at `xyz/w`.
    pub position: Vec4,
    pub space: LightSpace,
    pub attenuation: Attenuation,
    pub spot: Spot,
}

impl Default for Light {
    fn default() -> Self {
        Self {
            name: None,
            enabled: true,
            ambient: Vec3::ZERO,
            diffuse: Vec3::ZERO,
            specular: Vec3::ZERO,
            position: Vec4::new(0.0, 0.0, 1.0, 0.0),
            space: LightSpace::World,
            attenuation: Attenuation::default(),
            spot: Spot::default(),
        }
    }
}

/// The resolved kind of a light, after dividing by `w`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LightKind {
    /// Light arriving along `-direction`; `direction` is unit length and points towards the light.
    Directional { direction: Vec3 },
    /// A point light at `position`.
    Point { position: Vec3 },
}

impl Light {
    /// `GL_LIGHT0`'s defaults: white diffuse and specular, directional from +z.
    pub fn gl_light0() -> Self {
        Self {
            diffuse: Vec3::ONE,
            specular: Vec3::ONE,
            ..Self::default()
        }
    }

    pub fn is_directional(&self) -> bool {
        self.position.w == 0.0
    }

    /// True when a cone restricts the light. OpenGL 2.1 applies the cone whatever `w`: for a
    /// directional light it scales (or blacks out) the light by its one direction's angle.
    pub fn is_spot(&self) -> bool {
        self.spot.is_spot()
    }

    /// True when distance attenuation changes anything (point lights only).
    pub fn is_attenuated(&self) -> bool {
        !self.is_directional() && !self.attenuation.is_none()
    }

    /// The light in world space, given the camera's view matrix (world → eye).
    pub fn in_world(&self, view: Mat4) -> ResolvedLight {
        match self.space {
            LightSpace::World => self.resolve(Mat4::IDENTITY),
            LightSpace::Eye => self.resolve(view.inverse()),
        }
    }

    /// The light in eye space, given the camera's view matrix (world → eye).
    pub fn in_eye(&self, view: Mat4) -> ResolvedLight {
        match self.space {
            LightSpace::World => self.resolve(view),
            LightSpace::Eye => self.resolve(Mat4::IDENTITY),
        }
    }

    /// Transforms position and spot direction by `m` as OpenGL does when they are specified
    /// (position by the full matrix, spot direction by its upper 3x3).
    fn resolve(&self, m: Mat4) -> ResolvedLight {
        let p = m * self.position;
        let kind = if p.w == 0.0 {
            // In f64: the square of a direction like (1e-30, 1e-30, 1e-30) underflows in f32.
            LightKind::Directional {
                direction: p.truncate().as_dvec3().normalize_or_zero().as_vec3(),
            }
        } else {
            LightKind::Point {
                position: p.truncate() / p.w,
            }
        };
        let spot_direction = (Mat3::from_mat4(m) * self.spot.direction).normalize_or_zero();
        ResolvedLight {
            light: self.clone(),
            kind,
            spot_direction,
        }
    }
}

/// A light with its position and spot direction resolved into one coordinate frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ResolvedLight {
    pub light: Light,
    pub kind: LightKind,
    /// Unit spot direction in the same frame as `kind`.
    pub spot_direction: Vec3,
}
