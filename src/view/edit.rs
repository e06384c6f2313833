//! Edits of the scene's lighting state by field: what the editing panel and the script's `edit`
//! event both go through, so that a scripted test exercises the panel's code path.
//!
//! A field is named as the loader's validation errors name it (`lights[0].diffuse`,
//! `objects[2].material.front.shininess`, `light_model.two_sided`), its keys as in the scene
//! format (docs/scene-format.md), and a value is a TOML value (`[1.0, 0.5, 0.5]`, `30.0`,
//! `"eye"`). An edit is applied to a copy of the scene, which must then pass
//! [`validate`](crate::scene::validate) as a loaded scene does; a refused edit leaves the
//! scene as it was and returns the validator's message.

use std::path::Path;

use glam::{Vec3, Vec4};
use serde::de::DeserializeOwned;
use toml::Value;

use crate::scene::{Light, LightModel, Material, Scene, SceneError, SpotFalloff, preset, validate};

/// Which face's material an edit changes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Face {
    Front,
    Back,
    /// Both (`GL_FRONT_AND_BACK`).
    Both,
}

/// What an edit changes: a parsed field path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Field {
    Light {
        index: usize,
        key: String,
    },
    Material {
        object: usize,
        face: Face,
        key: String,
    },
    LightModel {
        key: String,
    },
}

impl Field {
    /// Parses `lights[I].KEY`, `objects[I].material[.front|.back].KEY` or `light_model.KEY`.
    pub fn parse(path: &str) -> Result<Field, String> {
        let bad = || {
            format!(
                "`{path}`: expected lights[I].KEY, objects[I].material.KEY, \
                 objects[I].material.front.KEY, objects[I].material.back.KEY or light_model.KEY"
            )
        };
        let indexed = |rest: &str| -> Option<(usize, String)> {
            let (index, rest) = rest.strip_prefix('[')?.split_once(']')?;
            Some((index.parse().ok()?, rest.strip_prefix('.')?.to_owned()))
        };
        if let Some(key) = path.strip_prefix("light_model.") {
            return Ok(Field::LightModel { key: key.into() });
        }
        if let Some(rest) = path.strip_prefix("lights") {
            let (index, key) = indexed(rest).ok_or_else(bad)?;
            return Ok(Field::Light { index, key });
        }
        if let Some(rest) = path.strip_prefix("objects") {
            let (object, rest) = indexed(rest).ok_or_else(bad)?;
            let rest = rest.strip_prefix("material.").ok_or_else(bad)?;
            let (face, key) = if let Some(key) = rest.strip_prefix("front.") {
                (Face::Front, key)
            } else if let Some(key) = rest.strip_prefix("back.") {
                (Face::Back, key)
            } else {
                (Face::Both, rest)
            };
            return Ok(Field::Material {
                object,
                face,
                key: key.into(),
            });
        }
        Err(bad())
    }
}

/// One change of one field.
#[derive(Debug, Clone, PartialEq)]
pub struct Edit {
    pub field: Field,
    pub value: Value,
}

impl Edit {
    pub fn new(field: &str, value: impl Into<Value>) -> Result<Edit, String> {
        Ok(Edit {
            field: Field::parse(field)?,
            value: value.into(),
        })
    }
}

/// `scene` with `edit` applied, if the result passes the loader's validation; else the
/// message, naming the field.
pub fn edited(scene: &Scene, edit: &Edit) -> Result<Scene, String> {
    let mut next = scene.clone();
    match &edit.field {
        Field::Light { index, key } => {
            let count = next.lights.len();
            let light = next
                .lights
                .get_mut(*index)
                .ok_or_else(|| format!("lights[{index}]: the scene has {count} lights"))?;
            set_light(light, key, &edit.value)
                .map_err(|m| format!("`lights[{index}].{key}`: {m}"))?;
        }
        Field::Material { object, face, key } => {
            let count = next.objects.len();
            let o = next
                .objects
                .get_mut(*object)
                .ok_or_else(|| format!("objects[{object}]: the scene has {count} objects"))?;
            let faces: Vec<&mut Material> = match face {
                Face::Front => vec![&mut o.material.front],
                Face::Back => vec![&mut o.material.back],
                Face::Both => vec![&mut o.material.front, &mut o.material.back],
            };
            for m in faces {
                set_material(m, key, &edit.value)
                    .map_err(|msg| format!("`objects[{object}].material.{key}`: {msg}"))?;
            }
        }
        Field::LightModel { key } => set_light_model(&mut next.light_model, key, &edit.value)
            .map_err(|m| format!("`light_model.{key}`: {m}"))?,
    }
    validate(&next, Path::new("edit")).map_err(|e| match e {
        SceneError::Invalid { field, message, .. } => format!("`{field}`: {message}"),
        other => other.to_string(),
    })?;
    Ok(next)
}

fn typed<T: DeserializeOwned>(value: &Value) -> Result<T, String> {
    value
        .clone()
        .try_into()
        .map_err(|e: toml::de::Error| e.message().trim_end().to_owned())
}

fn rgb(value: &Value) -> Result<Vec3, String> {
    typed::<[f32; 3]>(value).map(Vec3::from_array)
}

fn unknown(key: &str, keys: &str) -> String {
    format!("unknown key `{key}` (expected one of {keys})")
}

fn set_light(l: &mut Light, key: &str, value: &Value) -> Result<(), String> {
    match key {
        "enabled" => l.enabled = typed(value)?,
        "ambient" => l.ambient = rgb(value)?,
        "diffuse" => l.diffuse = rgb(value)?,
        "specular" => l.specular = rgb(value)?,
        "position" => l.position = Vec4::from_array(typed(value)?),
        "space" => l.space = typed(value)?,
        "attenuation" => {
            let [c, lin, q]: [f32; 3] = typed(value)?;
            (l.attenuation.constant, l.attenuation.linear) = (c, lin);
            l.attenuation.quadratic = q;
        }
        "spot_direction" => l.spot.direction = rgb(value)?,
        "spot_cutoff" => l.spot.cutoff_deg = typed(value)?,
        "spot_exponent" => {
            if let SpotFalloff::Smooth { .. } = l.spot.falloff {
                return Err("an exponent needs spot_falloff = \"opengl\"".into());
            }
            l.spot.exponent = typed(value)?
        }
        "spot_falloff" => {
            l.spot.falloff = match typed::<String>(value)?.as_str() {
                "opengl" => SpotFalloff::Exponent,
                "gltf" => {
                    l.spot.exponent = 0.0;
                    SpotFalloff::Smooth { inner_deg: 0.0 }
                }
                other => return Err(format!("`{other}` is not \"opengl\" or \"gltf\"")),
            }
        }
        "spot_inner_cutoff" => match &mut l.spot.falloff {
            SpotFalloff::Smooth { inner_deg } => *inner_deg = typed(value)?,
            SpotFalloff::Exponent => {
                return Err("an inner cone angle needs spot_falloff = \"gltf\"".into());
            }
        },
        _ => {
            return Err(unknown(
                key,
                "enabled, ambient, diffuse, specular, position, space, attenuation, \
                 spot_direction, spot_cutoff, spot_exponent, spot_falloff, spot_inner_cutoff",
            ));
        }
    }
    Ok(())
}

fn set_material(m: &mut Material, key: &str, value: &Value) -> Result<(), String> {
    match key {
        "ambient" => m.ambient = rgb(value)?,
        "diffuse" => m.diffuse = rgb(value)?,
        "specular" => m.specular = rgb(value)?,
        "emission" => m.emission = rgb(value)?,
        "shininess" => m.shininess = typed(value)?,
        "alpha" => m.alpha = typed(value)?,
        "preset" => {
            let name: String = typed(value)?;
            let p = preset(&name)
                .ok_or_else(|| format!("unknown preset `{name}` (`illum presets` lists them)"))?;
            // The preset's Phong values; the textures stay, and the glTF definition goes
            // (the path tracer would render it instead of the preset).
            *m = Material {
                textures: m.textures.take(),
                ..p
            };
        }
        "metal_roughness.base_color"
        | "metal_roughness.metallic"
        | "metal_roughness.roughness"
        | "metal_roughness.specular" => {
            let mr = m
                .metal_roughness
                .as_mut()
                .ok_or("the material has no metal_roughness definition")?;
            match key {
                "metal_roughness.base_color" => mr.base_color = rgb(value)?,
                "metal_roughness.metallic" => mr.metallic = typed(value)?,
                "metal_roughness.roughness" => mr.roughness = typed(value)?,
                _ => mr.specular = typed(value)?,
            }
            mr.check().map_err(|(k, why)| format!("{k}: {why}"))?;
        }
        _ => {
            return Err(unknown(
                key,
                "ambient, diffuse, specular, emission, shininess, alpha, preset, \
                 metal_roughness.base_color, .metallic, .roughness, .specular",
            ));
        }
    }
    Ok(())
}

fn set_light_model(lm: &mut LightModel, key: &str, value: &Value) -> Result<(), String> {
    match key {
        "ambient" => lm.ambient = rgb(value)?,
        "local_viewer" => lm.local_viewer = typed(value)?,
        "two_sided" => lm.two_sided = typed(value)?,
        "specular_model" => lm.specular_model = typed(value)?,
        "lighting" => lm.lighting = typed(value)?,
        "color_control" => lm.color_control = typed(value)?,
        _ => {
            return Err(unknown(
                key,
                "ambient, local_viewer, two_sided, specular_model, lighting, color_control",
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{LightSpace, default_scene};

    fn apply(scene: &Scene, field: &str, value: impl Into<Value>) -> Result<Scene, String> {
        edited(scene, &Edit::new(field, value)?)
    }

    #[test]
    fn fields_parse_as_validation_names_them() {
        assert_eq!(
            Field::parse("objects[2].material.front.shininess").unwrap(),
            Field::Material {
                object: 2,
                face: Face::Front,
                key: "shininess".into()
            }
        );
        assert_eq!(
            Field::parse("lights[10].spot_cutoff").unwrap(),
            Field::Light {
                index: 10,
                key: "spot_cutoff".into()
            }
        );
        for bad in [
            "lights.diffuse",
            "lights[x].diffuse",
            "objects[0].shininess",
            "camera.eye",
        ] {
            assert!(Field::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn an_edit_changes_only_its_field() {
        let scene = default_scene();
        let next = apply(
            &scene,
            "objects[1].material.back.diffuse",
            vec![0.5, 0.25, 1.0],
        )
        .unwrap();
        assert_eq!(
            next.objects[1].material.back.diffuse,
            Vec3::new(0.5, 0.25, 1.0)
        );
        let mut expected = scene.clone();
        expected.objects[1].material.back.diffuse = Vec3::new(0.5, 0.25, 1.0);
        assert_eq!(next, expected);
        let next = apply(&scene, "lights[0].space", "eye").unwrap();
        assert_eq!(next.lights[0].space, LightSpace::Eye);
        let next = apply(&scene, "light_model.two_sided", true).unwrap();
        assert!(next.light_model.two_sided);
    }

    #[test]
    fn a_preset_sets_both_faces_phong_values() {
        let scene = default_scene();
        let next = apply(&scene, "objects[0].material.preset", "ruby").unwrap();
        let ruby = preset("ruby").unwrap();
        assert_eq!(next.objects[0].material.front, ruby);
        assert_eq!(next.objects[0].material.back, ruby);
        assert!(apply(&scene, "objects[0].material.preset", "unobtainium").is_err());
    }

    #[test]
    fn edits_are_validated_as_the_loader_validates() {
        let scene = default_scene();
        let e = apply(&scene, "lights[0].spot_cutoff", 100.0).unwrap_err();
        assert!(
            e.contains("lights[0].spot_cutoff") && e.contains("100"),
            "{e}"
        );
        let e = apply(&scene, "objects[0].material.diffuse", vec![-1.0, 0.0, 0.0]).unwrap_err();
        assert!(e.contains("negative"), "{e}");
        let e = apply(&scene, "light_model.ambient", vec![f64::NAN, 0.0, 0.0]).unwrap_err();
        assert!(e.contains("finite"), "{e}");
        let e = apply(&scene, "lights[0].attenuation", vec![0.0, 0.0, 0.0]).unwrap_err();
        assert!(e.contains("attenuation"), "{e}");
        let e = apply(&scene, "lights[0].diffuse", 3.0).unwrap_err();
        assert!(e.contains("lights[0].diffuse"), "{e}");
        let e = apply(&scene, "lights[0].difuse", 3.0).unwrap_err();
        assert!(e.contains("unknown key `difuse`"), "{e}");
        let e = apply(&scene, "lights[5].enabled", false).unwrap_err();
        assert!(e.contains("1 lights"), "{e}");
    }
}
