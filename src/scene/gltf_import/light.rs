//! KHR_lights_punctual → OpenGL lights (see docs/gltf-mapping.md).
//!
//! glTF intensities are photometric: candela (lm/sr) for point and spot lights, lux (lm/m²) for
//! directional ones. Dividing by 683 lm/W gives the radiometric W/sr and W/m² that our lights
//! carry, which is how Blender's exporter converts its watts (a 50 W point light is written as
//! 50/(4π)·683 = 2717.57 cd; a 1 W/m² sun as 683 lx), so the imported scene is as bright as it
//! was in Blender.

use std::path::Path;

use glam::{Mat4, Vec3, Vec4};

use super::super::{Attenuation, Light, LightSpace, SceneError, Spot};

/// The luminous efficacy that converts glTF's lumens to watts (the definition of the candela).
pub const LUMENS_PER_WATT: f32 = 683.0;

/// OpenGL spot exponent standing in for glTF's smooth inner-to-outer cone falloff.
///
/// glTF's reference falloff is `t²` with
/// `t = clamp((cos θ − cos outer)/(cos inner − cos outer), 0, 1)`; OpenGL's is `cos^e θ` inside
/// the cutoff. We choose `e` so that both agree at the mid angle `θm = (inner + outer)/2`:
/// `e = ln(tm²)/ln(cos θm)`. Both are then 1 on the axis, equal at θm, and small near the outer
/// edge. A hard-edged cone (`inner ≥ outer`) gets `e = 0`.
pub fn spot_exponent(inner_rad: f32, outer_rad: f32) -> f32 {
    if inner_rad >= outer_rad || outer_rad <= 0.0 {
        return 0.0;
    }
    let mid = 0.5 * (inner_rad + outer_rad);
    let (cos_in, cos_out, cos_mid) = (
        inner_rad.max(0.0).cos() as f64,
        outer_rad.cos() as f64,
        mid.cos() as f64,
    );
    let t = (cos_mid - cos_out) / (cos_in - cos_out);
    ((t * t).ln() / cos_mid.ln()) as f32
}

/// glTF's reference spot falloff at angle `theta` from the axis (KHR_lights_punctual README).
pub fn gltf_spot_falloff(inner_rad: f32, outer_rad: f32, theta_rad: f32) -> f32 {
    let (cos_in, cos_out) = (inner_rad.cos(), outer_rad.cos());
    let scale = 1.0 / (cos_in - cos_out).max(0.001);
    let t = ((theta_rad.cos() - cos_out) * scale).clamp(0.0, 1.0);
    t * t
}

/// Converts light `light` placed by node world matrix `world`.
pub(super) fn convert(
    path: &Path,
    light: &gltf::khr_lights_punctual::Light,
    world: Mat4,
    node_name: Option<&str>,
) -> Result<Light, SceneError> {
    use gltf::khr_lights_punctual::Kind;
    let field = format!("KHR_lights_punctual.lights[{}]", light.index());
    let colour = Vec3::from_array(light.color());
    let intensity = light.intensity();
    if !colour.is_finite()
        || !intensity.is_finite()
        || intensity < 0.0
        || colour.min_element() < 0.0
    {
        return Err(SceneError::invalid(
            path,
            &field,
            format!("colour {colour} and intensity {intensity} must be finite and non-negative"),
        ));
    }
    if let Some(range) = light.range() {
        log::warn!(
            "{}: {field}: range {range} is ignored; the light falls off as 1/d² everywhere",
            path.display()
        );
    }
    let radiometric = colour * intensity / LUMENS_PER_WATT;
    let position = world.transform_point3(Vec3::ZERO);
    // Lights shine along the node's local −Z.
    let forward = world.transform_vector3(Vec3::NEG_Z).normalize_or_zero();
    if !position.is_finite() || forward == Vec3::ZERO {
        return Err(SceneError::invalid(
            path,
            &field,
            "its node's transform is degenerate (non-finite or zero scale)",
        ));
    }
    let mut out = Light {
        name: light.name().or(node_name).map(str::to_string),
        enabled: true,
        ambient: Vec3::ZERO,
        diffuse: radiometric,
        specular: radiometric,
        position: position.extend(1.0),
        space: LightSpace::World,
        // Punctual lights follow the inverse-square law.
        attenuation: Attenuation {
            constant: 0.0,
            linear: 0.0,
            quadratic: 1.0,
        },
        spot: Spot::default(),
    };
    match light.kind() {
        Kind::Point => {}
        Kind::Directional => {
            out.position = Vec4::from((-forward, 0.0));
            out.attenuation = Attenuation::default();
        }
        Kind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => {
            if !(outer_cone_angle > 0.0 && outer_cone_angle <= std::f32::consts::FRAC_PI_2) {
                return Err(SceneError::invalid(
                    path,
                    format!("{field}.spot.outerConeAngle"),
                    format!("{outer_cone_angle} must be in (0, π/2]"),
                ));
            }
            if !(inner_cone_angle >= 0.0 && inner_cone_angle < outer_cone_angle) {
                return Err(SceneError::invalid(
                    path,
                    format!("{field}.spot.innerConeAngle"),
                    format!("{inner_cone_angle} must be in [0, outerConeAngle)"),
                ));
            }
            out.spot = Spot {
                direction: forward,
                cutoff_deg: outer_cone_angle.to_degrees(),
                exponent: spot_exponent(inner_cone_angle, outer_cone_angle),
            };
        }
    }
    Ok(out)
}
