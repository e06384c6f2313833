//! glTF materials → OpenGL materials: the PBR metallic-roughness mapping, emission, and the
//! `extras.illum` block that carries exact Phong values (see docs/gltf-mapping.md).

use std::path::Path;

use glam::Vec3;
use serde::Deserialize;

use super::super::{Material, SceneError};

/// Smallest GGX α we map: α = 0.01 gives shininess 2/α² − 2 = 19998 instead of ∞ at roughness 0.
pub const MIN_ALPHA: f32 = 0.01;

/// Dielectric reflectance at normal incidence: glTF's metallic-roughness model uses F0 = 0.04.
pub const DIELECTRIC_F0: f32 = 0.04;

/// Phong material from glTF's metallic-roughness factors:
/// diffuse = base·(1 − metallic), specular = mix(0.04, base, metallic),
/// shininess n = 2/α² − 2 with α = roughness² (clamped to [`MIN_ALPHA`], 1]), ambient = diffuse
/// (`glColorMaterial(GL_AMBIENT_AND_DIFFUSE)`), emission = emissive·strength.
pub fn pbr_to_phong(
    base_color: Vec3,
    metallic: f32,
    roughness: f32,
    emission: Vec3,
    alpha: f32,
) -> Material {
    let metallic = metallic.clamp(0.0, 1.0);
    let diffuse = base_color * (1.0 - metallic);
    Material {
        ambient: diffuse,
        diffuse,
        specular: Vec3::splat(DIELECTRIC_F0).lerp(base_color, metallic),
        emission,
        shininess: shininess_from_roughness(roughness),
        alpha,
        textures: None,
    }
}

/// The Blinn-Phong exponent whose lobe matches a Beckmann/GGX lobe of width α = roughness²
/// (Walter et al. 2007): n = 2/α² − 2; roughness 1 gives 0.
pub fn shininess_from_roughness(roughness: f32) -> f32 {
    let alpha = (roughness.clamp(0.0, 1.0) * roughness.clamp(0.0, 1.0)).max(MIN_ALPHA);
    (2.0 / (alpha * alpha) - 2.0).max(0.0)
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
/// is an error naming `field` (e.g. `materials[2].extras.illum.diffuse`).
pub(super) fn apply_extras(
    path: &Path,
    field: &str,
    extras: Option<&str>,
    front: Material,
) -> Result<(Material, Material), SceneError> {
    let illum = extras
        .and_then(|raw| serde_json::from_str::<Extras>(raw).ok())
        .and_then(|e| e.illum);
    let Some(illum) = illum else {
        return Ok((front.clone(), front));
    };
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
    let values = [
        r,
        g,
        b,
        a,
        pbr.metallic_factor(),
        pbr.roughness_factor(),
        strength,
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
    let front = pbr_to_phong(
        Vec3::new(r, g, b),
        pbr.metallic_factor(),
        pbr.roughness_factor(),
        emission,
        alpha,
    );
    let extras = material.extras().as_ref().map(|raw| raw.get());
    apply_extras(path, &field, extras, front)
}
