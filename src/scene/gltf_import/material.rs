//! glTF materials → illum materials: the metallic-roughness definition with its Phong mapping,
//! emission, and the `extras.illum` block that carries exact Phong values (see
//! docs/gltf-mapping.md).

use std::path::Path;

use glam::Vec3;
use serde::Deserialize;

use super::super::{Material, MetalRoughness, SceneError};

pub use super::super::metal_roughness::{DIELECTRIC_F0, MIN_ALPHA, shininess_from_roughness};

/// The material of glTF's metallic-roughness factors: the definition itself (for the path
/// tracer) and its Phong reading, [`MetalRoughness::phong`] (for the local model). Factors
/// outside [0, 1], which glTF forbids, are clamped into it. The dielectric layer has glTF's
/// core strength (KHR_materials_specular's factor 1).
pub fn pbr_to_phong(
    base_color: Vec3,
    metallic: f32,
    roughness: f32,
    emission: Vec3,
    alpha: f32,
) -> Material {
    metal_roughness(base_color, metallic, roughness, 1.0).phong(emission, alpha)
}

fn metal_roughness(
    base_color: Vec3,
    metallic: f32,
    roughness: f32,
    specular: f32,
) -> MetalRoughness {
    MetalRoughness {
        base_color: base_color.clamp(Vec3::ZERO, Vec3::ONE),
        metallic: metallic.clamp(0.0, 1.0),
        roughness: roughness.clamp(0.0, 1.0),
        specular: specular.clamp(0.0, 1.0),
    }
}

/// `extras: {"illum": {...}}` on a material: exact OpenGL values that override the mapping.
/// Every key is optional; a missing one keeps the mapped value. `back` gives a different
/// back-face material (for two-sided lighting) with the same keys, defaulting to the front.
#[derive(Debug, Default, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct PhongValues {
    ambient: Option<[f32; 3]>,
    diffuse: Option<[f32; 3]>,
    specular: Option<[f32; 3]>,
    emission: Option<[f32; 3]>,
    shininess: Option<f32>,
    alpha: Option<f32>,
    back: Option<Box<PhongValues>>,
}

/// The `illum` member of a material's `extras`, if any.
#[derive(Deserialize)]
struct Extras {
    illum: Option<serde_json::Value>,
}

/// Applies a material's `extras.illum` block to the mapped `front`; returns front and back.
/// Extras without an `illum` key (other tools' data) are left alone; a malformed `illum` block
/// is an error naming `field` (e.g. `materials[2].extras.illum.diffuse`). A material with such
/// a block is a Phong material written out exactly, so it loses its metal/roughness reading
/// and the path tracer renders its Phong values.
pub(super) fn apply_extras(
    path: &Path,
    field: &str,
    extras: Option<&str>,
    mut front: Material,
) -> Result<(Material, Material), SceneError> {
    let illum = extras
        .and_then(|raw| serde_json::from_str::<Extras>(raw).ok())
        .and_then(|e| e.illum);
    let Some(illum) = illum else {
        return Ok((front.clone(), front));
    };
    front.metal_roughness = None;
    let field = format!("{field}.extras.illum");
    let parsed: PhongValues = serde_json::from_value(illum)
        .map_err(|e| SceneError::invalid(path, &field, e.to_string()))?;
    let front = override_with(path, &field, front, &parsed)?;
    let back = match &parsed.back {
        Some(values) if values.back.is_some() => {
            return Err(SceneError::invalid(
                path,
                format!("{field}.back.back"),
                "a back material has no back of its own",
            ));
        }
        Some(values) => override_with(path, &format!("{field}.back"), front.clone(), values)?,
        None => front.clone(),
    };
    Ok((front, back))
}

fn override_with(
    path: &Path,
    field: &str,
    mut m: Material,
    v: &PhongValues,
) -> Result<Material, SceneError> {
    let colour = |key: &str, value: Option<[f32; 3]>, into: &mut Vec3| {
        if let Some(c) = value {
            if !c.iter().all(|x| x.is_finite() && *x >= 0.0) {
                return Err(SceneError::invalid(
                    path,
                    format!("{field}.{key}"),
                    format!("{c:?} must be finite and non-negative"),
                ));
            }
            *into = Vec3::from_array(c);
        }
        Ok(())
    };
    colour("ambient", v.ambient, &mut m.ambient)?;
    colour("diffuse", v.diffuse, &mut m.diffuse)?;
    colour("specular", v.specular, &mut m.specular)?;
    colour("emission", v.emission, &mut m.emission)?;
    if let Some(s) = v.shininess {
        if !(s.is_finite() && s >= 0.0) {
            return Err(SceneError::invalid(
                path,
                format!("{field}.shininess"),
                format!("{s} must be finite and ≥ 0"),
            ));
        }
        m.shininess = s;
    }
    if let Some(a) = v.alpha {
        if !(0.0..=1.0).contains(&a) {
            return Err(SceneError::invalid(
                path,
                format!("{field}.alpha"),
                format!("{a} must be in [0, 1]"),
            ));
        }
        m.alpha = a;
    }
    Ok(m)
}

/// Converts glTF material `material` (index `index`) to front and back OpenGL materials.
pub(super) fn convert(
    path: &Path,
    material: &gltf::Material,
) -> Result<(Material, Material), SceneError> {
    let field = match material.index() {
        Some(i) => format!("materials[{i}]"),
        None => "default material".to_string(),
    };
    let pbr = material.pbr_metallic_roughness();
    let [r, g, b, a] = pbr.base_color_factor();
    let strength = material.emissive_strength().unwrap_or(1.0);
    let emission = Vec3::from_array(material.emissive_factor()) * strength;
    let alpha = match material.alpha_mode() {
        gltf::material::AlphaMode::Opaque => 1.0,
        _ => a,
    };
    // KHR_materials_specular: the dielectric layer's strength. Its colour factor and
    // textures are not read.
    let specular = material.specular();
    let specular_factor = specular.as_ref().map_or(1.0, |s| s.specular_factor());
    if let Some(s) = &specular
        && (s.specular_color_factor() != [1.0; 3]
            || s.specular_texture().is_some()
            || s.specular_color_texture().is_some())
    {
        log::warn!(
            "{}: {field}: KHR_materials_specular's colour factor and textures are ignored; \
             using specularFactor {specular_factor}",
            path.display()
        );
    }
    let values = [
        r,
        g,
        b,
        a,
        pbr.metallic_factor(),
        pbr.roughness_factor(),
        strength,
        specular_factor,
    ];
    if values.iter().any(|v| !v.is_finite()) || !emission.is_finite() {
        return Err(SceneError::invalid(
            path,
            &field,
            "non-finite colour, metallic, roughness or emissive value",
        ));
    }
    // Base colour and emissive textures are read by `texture.rs`.
    let textured = pbr.metallic_roughness_texture().is_some()
        || material.normal_texture().is_some()
        || material.occlusion_texture().is_some();
    if textured {
        log::warn!(
            "{}: {field}: metallic-roughness, normal and occlusion textures are ignored",
            path.display()
        );
    }
    let front = metal_roughness(
        Vec3::new(r, g, b),
        pbr.metallic_factor(),
        pbr.roughness_factor(),
        specular_factor,
    )
    .phong(emission, alpha);
    let extras = material.extras().as_ref().map(|raw| raw.get());
    apply_extras(path, &field, extras, front)
}
