//! The TOML form of a loaded scene's camera, lights, light model and render settings, exactly as
//! a scene file would give them (the schema's own types, serialised), so that `--set` overrides
//! reach scenes that did not come from a TOML file (OBJ, glTF) and are read back through the
//! same loader and validator. Objects and materials are left out: their meshes and textures come
//! from the file.

use std::path::Path;

use serde::Serialize;

use super::schema::{CameraSpec, LightModelSpec, LightSpec, RenderSpec};
use super::write::{camera_spec, light_model_spec, light_spec, render_spec};
use crate::scene::{Scene, SceneError};

/// The top-level keys this form has.
pub const KEYS: [&str; 5] = ["name", "camera", "light", "light_model", "render"];

#[derive(Serialize)]
struct ModelFile {
    name: String,
    camera: CameraSpec,
    light: Vec<LightSpec>,
    light_model: LightModelSpec,
    render: RenderSpec,
}

/// The scene's non-geometry state as a scene file's top-level table (written as `illum view`'s
/// Save writes it).
pub fn scene_table(scene: &Scene, path: &Path) -> Result<toml::Table, SceneError> {
    let file = ModelFile {
        name: scene.name.clone(),
        camera: camera_spec(&scene.camera),
        light: scene.lights.iter().map(light_spec).collect(),
        light_model: light_model_spec(scene),
        render: render_spec(scene),
    };
    // TOML integers are i64: a seed above i64::MAX has no TOML form.
    toml::Table::try_from(file).map_err(|e| SceneError::invalid(path, "settings", e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::file::{convert, parse_file};

    /// The TOML form reads back as the same camera, lights, light model and settings.
    #[test]
    fn the_toml_form_reads_back_unchanged() {
        let path = Path::new("scenes/spotlight.toml");
        let text = std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/spotlight.toml"),
        )
        .unwrap();
        let scene = crate::scene::parse_scene(&text, path).unwrap();
        let table = scene_table(&scene, path).unwrap();
        let back = convert::scene_from_file(
            parse_file(&toml::to_string(&table).unwrap(), path).unwrap(),
            path,
        )
        .unwrap();
        assert_eq!(back.name, scene.name);
        assert_eq!(back.camera, scene.camera);
        assert_eq!(back.lights, scene.lights);
        assert_eq!(back.light_model, scene.light_model);
        assert_eq!(back.settings, scene.settings);
    }
}
