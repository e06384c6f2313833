//! KHR_lights_punctual → OpenGL lights (see docs/gltf-mapping.md).
//!
//! glTF intensities are photometric: candela (lm/sr) for point and spot lights, lux (lm/m²) for
//! directional ones. Dividing by 683 lm/W gives radiometric W/sr and W/m², which is how
//! Blender's exporter converts its watts (a 50 W point light is written as
//! 50/(4π)·683 = 2717.57 cd; a 1 W/m² sun as 683 lx). A light colour `I` of ours means radiant
//! intensity (or irradiance) `π·I` (docs/conventions.md), so the colour is the glTF value over
//! `683·π`, and the imported scene is as bright as it was in Blender.
//!
//! Spots keep glTF's own smooth falloff between the inner and outer cone
//! ([`SpotFalloff::Smooth`]).

use std::path::Path;

use glam::{Mat4, Vec3, Vec4};

use super::super::{Attenuation, Light, LightSpace, SceneError, Spot, SpotFalloff};

/// The luminous efficacy that converts glTF's lumens to watts (the definition of the candela).
pub const LUMENS_PER_WATT: f32 = 683.0;

/// glTF candela (or lux) per unit of our light colour: `683 lm/W · π`, since a colour `I`
/// means radiant intensity `π·I` W/sr (irradiance `π·I` W/m² for directional lights).
pub const GLTF_INTENSITY_PER_COLOUR: f64 = 683.0 * std::f64::consts::PI;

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
    let radiometric =
        (colour.as_dvec3() * (intensity as f64 / GLTF_INTENSITY_PER_COLOUR)).as_vec3();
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
                exponent: 0.0,
                falloff: SpotFalloff::Smooth {
                    inner_deg: inner_cone_angle.to_degrees(),
                },
            };
        }
    }
    Ok(out)
}
