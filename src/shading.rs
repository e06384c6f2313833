//! The local lighting equation of OpenGL 2.1 §2.14.1 in `f64`: the reference the Vulkan shaders
//! are tested against. Written from the specification, not from the shaders.
//!
//! Everything is evaluated in eye space (the eye at the origin looking down `-z`). For light `i`
//! with `L` the unit vector from the surface point towards the light, `n` the unit normal and
//! `V` the unit vector towards the eye (`(0,0,1)` without a local viewer):
//!
//! ```text
//! c = e_m + a_m·a_global
//!   + Σ_i att_i · spot_i · [a_m·a_i + max(n·L,0)·d_m·d_i + f_i·max(n·h,0)^s·s_m·s_i]
//! ```
//!
//! * `att_i = 1/(k0 + k1·d + k2·d²)` for point lights, 1 for directional ones;
//! * `spot_i = max(-L·ŝ, 0)^exponent` inside the cone `-L·ŝ ≥ cos(cutoff)`, 0 outside, 1 when the
//!   cutoff is 180°. The cone applies to directional lights too (`L` is then their direction),
//!   as the specification's equation has it and Mesa does. With glTF's smooth falloff (an
//!   extension beyond OpenGL 2.1) `spot_i = t²`,
//!   `t = clamp((-L·ŝ − cos cutoff) / (cos inner − cos cutoff), 0, 1)`;
//! * `f_i = 0` when `n·L ≤ 0`, else 1;
//! * Blinn (OpenGL): `h = normalize(L + V)`; Phong (the notes): `max(r·V, 0)^s` with
//!   `r = 2(n·L)n − L`;
//! * two-sided lighting: a back face uses the back material and `−n`;
//! * `0^0 = 1` (shininess or spot exponent 0 gives a factor of 1).
//!
//! With `GL_COLOR_MATERIAL`, [`shade_vertex`] first puts a vertex's colour in place of the
//! material term(s) `glColorMaterial` chose (OpenGL 2.1 §2.14.3), then lights as above; with
//! lighting off it returns the vertex colour (OpenGL's current colour).
//!
//! Degenerate inputs have defined results instead of NaN: a zero normal, a light exactly on the
//! surface (`d = 0`, so `L = 0`) or a zero `L + V` give a zero vector, which contributes no
//! diffuse or specular light. An attenuation denominator below [`MIN_ATTENUATION_DENOMINATOR`]
//! is raised to it, so the factor stays finite.

use glam::{DMat3, DMat4, DVec3, DVec4};

use crate::scene::{
    ColorMaterial, FacedMaterial, Light, LightSpace, Material, Scene, SpecularModel, SpotFalloff,
};

/// Smallest attenuation denominator used: keeps `att` finite for a light on the surface with
/// `constant = 0`. The shaders use the same bound.
pub const MIN_ATTENUATION_DENOMINATOR: f64 = 1e-30;

/// One enabled light in eye space, in `f64`.
#[derive(Debug, Clone, PartialEq)]
pub struct EyeLight {
    pub ambient: DVec3,
    pub diffuse: DVec3,
    pub specular: DVec3,
    /// `w = 0`: unit direction towards the light; `w = 1`: the light's eye-space position.
    pub position: DVec4,
    /// Unit spot direction in eye space.
    pub spot_direction: DVec3,
    /// Degrees; 180 means no cone.
    pub spot_cutoff_deg: f64,
    pub spot_exponent: f64,
    /// Degrees: glTF's inner cone angle when the spot uses its smooth falloff instead of the
    /// exponent.
    pub spot_inner_deg: Option<f64>,
    /// `(constant, linear, quadratic)`.
    pub attenuation: DVec3,
}

impl EyeLight {
    /// Resolves `light` into eye space with the camera's world → eye matrix, in `f64`.
    pub fn from_light(light: &Light, view: DMat4) -> Self {
        let m = match light.space {
            LightSpace::World => view,
            LightSpace::Eye => DMat4::IDENTITY,
        };
        let p = m * light.position.as_dvec4();
        let position = if p.w == 0.0 {
            p.truncate().normalize_or_zero().extend(0.0)
        } else {
            (p.truncate() / p.w).extend(1.0)
        };
        let spot_direction =
            (DMat3::from_mat4(m) * light.spot.direction.as_dvec3()).normalize_or_zero();
        let a = light.attenuation;
        Self {
            ambient: light.ambient.as_dvec3(),
            diffuse: light.diffuse.as_dvec3(),
            specular: light.specular.as_dvec3(),
            position,
            spot_direction,
            spot_cutoff_deg: light.spot.cutoff_deg as f64,
            spot_exponent: light.spot.exponent as f64,
            spot_inner_deg: match light.spot.falloff {
                SpotFalloff::Exponent => None,
                SpotFalloff::Smooth { inner_deg } => Some(inner_deg as f64),
            },
            attenuation: DVec3::new(a.constant as f64, a.linear as f64, a.quadratic as f64),
        }
    }
}

/// The lighting state of a scene seen from its camera: enabled lights in eye space plus the
/// light model.
#[derive(Debug, Clone, PartialEq)]
pub struct LightingEnv {
    pub lights: Vec<EyeLight>,
    pub global_ambient: DVec3,
    pub local_viewer: bool,
    pub two_sided: bool,
    pub specular_model: SpecularModel,
    /// `GL_LIGHTING`; when off, [`shade_eye`] returns the front diffuse colour.
    pub lighting: bool,
    /// `GL_NORMALIZE`: when off, [`shade_eye`] lights with the normal as given (any rescaling
    /// is the caller's, as it is part of transforming the normal into eye space).
    pub normalize: bool,
    /// `GL_COLOR_MATERIAL` with its face and mode; `None` when off.
    pub color_material: Option<ColorMaterial>,
}

impl LightingEnv {
    pub fn from_scene(scene: &Scene) -> Self {
        let view = scene.camera.view().as_dmat4();
        let lm = &scene.light_model;
        Self {
            lights: scene
                .enabled_lights()
                .map(|l| EyeLight::from_light(l, view))
                .collect(),
            global_ambient: lm.ambient.as_dvec3(),
            local_viewer: lm.local_viewer,
            two_sided: lm.two_sided,
            specular_model: lm.specular_model,
            lighting: lm.lighting,
            normalize: scene.settings.normalize,
            color_material: scene.settings.color_material,
        }
    }
}

/// `v / |v|`, or zero when `v` is zero or not finite.
fn safe_normalize(v: DVec3) -> DVec3 {
    let len = v.length();
    if len > 0.0 && len.is_finite() {
        v / len
    } else {
        DVec3::ZERO
    }
}

/// `base^exponent` for `base ≥ 0`, with `0^0 = 1`.
fn power(base: f64, exponent: f64) -> f64 {
    base.max(0.0).powf(exponent)
}

/// The spot factor of `light` at `cos_angle = -L·ŝ`.
pub fn spot_factor(light: &EyeLight, cos_angle: f64) -> f64 {
    if light.spot_cutoff_deg == 180.0 {
        return 1.0;
    }
    let cos_cutoff = light.spot_cutoff_deg.to_radians().cos();
    match light.spot_inner_deg {
        None if cos_angle >= cos_cutoff => power(cos_angle, light.spot_exponent),
        None => 0.0,
        Some(inner) => {
            let t = (cos_angle - cos_cutoff) / (inner.to_radians().cos() - cos_cutoff);
            let t = t.clamp(0.0, 1.0);
            t * t
        }
    }
}

/// The colour (RGB, unclamped) of a surface point with eye-space position and normal. The
/// normal need not be unit length (it is normalised unless `env.normalize` is off). `front_facing` comes from window-space winding; it selects
/// the back material and flips the normal only with two-sided lighting.
pub fn shade_eye(
    env: &LightingEnv,
    material: &FacedMaterial,
    position_eye: DVec3,
    normal_eye: DVec3,
    front_facing: bool,
) -> DVec3 {
    if !env.lighting {
        return material.front.diffuse.as_dvec3();
    }
    let mut n = if env.normalize {
        safe_normalize(normal_eye)
    } else if normal_eye.is_finite() {
        normal_eye
    } else {
        DVec3::ZERO
    };
    let m: &Material = if env.two_sided && !front_facing {
        n = -n;
        &material.back
    } else {
        &material.front
    };
    let (a_m, d_m, s_m) = (
        m.ambient.as_dvec3(),
        m.diffuse.as_dvec3(),
        m.specular.as_dvec3(),
    );
    let shininess = m.shininess as f64;
    let v = if env.local_viewer {
        safe_normalize(-position_eye)
    } else {
        DVec3::Z
    };
    let mut c = m.emission.as_dvec3() + a_m * env.global_ambient;
    for light in &env.lights {
        let (l, att) = if light.position.w == 0.0 {
            (light.position.truncate(), 1.0)
        } else {
            let to_light = light.position.truncate() - position_eye;
            let d = to_light.length();
            let l = safe_normalize(to_light);
            let k = light.attenuation;
            let att = 1.0 / (k.x + k.y * d + k.z * d * d).max(MIN_ATTENUATION_DENOMINATOR);
            (l, att)
        };
        let spot = spot_factor(light, (-l).dot(light.spot_direction));
        let n_dot_l = n.dot(l);
        let mut term = a_m * light.ambient + n_dot_l.max(0.0) * d_m * light.diffuse;
        if n_dot_l > 0.0 {
            let base = match env.specular_model {
                SpecularModel::Blinn => n.dot(safe_normalize(l + v)),
                SpecularModel::Phong => (2.0 * n_dot_l * n - l).dot(v),
            };
            term += power(base, shininess) * s_m * light.specular;
        }
        c += att * spot * term;
    }
    c
}

/// [`shade_eye`] at a vertex whose colour (linear RGBA) is `color`: with lighting off the colour
/// itself, else lit with the material colour material makes of it. Without a colour, or with
/// colour material off, exactly [`shade_eye`].
pub fn shade_vertex(
    env: &LightingEnv,
    material: &FacedMaterial,
    color: Option<glam::Vec4>,
    position_eye: DVec3,
    normal_eye: DVec3,
    front_facing: bool,
) -> DVec3 {
    let Some(color) = color else {
        return shade_eye(env, material, position_eye, normal_eye, front_facing);
    };
    if !env.lighting {
        return color.truncate().as_dvec3();
    }
    match env.color_material {
        Some(cm) => shade_eye(
            env,
            &cm.apply(material, color),
            position_eye,
            normal_eye,
            front_facing,
        ),
        None => shade_eye(env, material, position_eye, normal_eye, front_facing),
    }
}

/// OpenGL's colour clamp to `[0, 1]` (applied per vertex before interpolation in Gouraud mode).
pub fn clamp_color(c: DVec3) -> DVec3 {
    c.clamp(DVec3::ZERO, DVec3::ONE)
}

#[cfg(test)]
#[path = "shading_tests.rs"]
mod tests;
