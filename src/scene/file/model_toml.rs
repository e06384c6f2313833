//! The TOML form of a loaded scene's camera, lights, light model and render settings, exactly as
//! a scene file would give them (the schema's own types, serialised), so that `--set` overrides
//! reach scenes that did not come from a TOML file (OBJ, glTF) and are read back through the
//! same loader and validator. Objects and materials are left out: their meshes and textures come
//! from the file.

use std::path::Path;

use serde::Serialize;

use super::schema::{
    CameraSpec, ColorMaterialSpec, LightModelSpec, LightSpec, RenderSpec, SpotFalloffSpec,
};
use crate::scene::{Camera, Light, Scene, SceneError, SpotFalloff};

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

/// The scene's non-geometry state as a scene file's top-level table.
pub fn scene_table(scene: &Scene, path: &Path) -> Result<toml::Table, SceneError> {
    let s = &scene.settings;
    let lm = &scene.light_model;
    let file = ModelFile {
        name: scene.name.clone(),
        camera: camera(&scene.camera),
        light: scene.lights.iter().map(light).collect(),
        light_model: LightModelSpec {
            ambient: Some(lm.ambient.to_array()),
            local_viewer: Some(lm.local_viewer),
            two_sided: Some(lm.two_sided),
            specular_model: Some(lm.specular_model),
            lighting: Some(lm.lighting),
            color_control: Some(lm.color_control),
        },
        render: RenderSpec {
            width: Some(s.width),
            height: Some(s.height),
            background: Some(s.background.to_array().to_vec()),
            shading: Some(s.shading),
            flat_source: Some(s.flat_source),
            cull_face: s.cull_face,
            front_face: Some(s.front_face),
            normalize: Some(s.normalize),
            rescale_normal: Some(s.rescale_normal),
            color_material: s.color_material.map(|c| ColorMaterialSpec {
                face: Some(c.face),
                mode: Some(c.mode),
            }),
            spp: Some(s.samples_per_pixel),
            max_depth: Some(s.max_depth),
            seed: Some(s.seed),
            time_budget: s.time_budget_s,
            target_error: s.target_error,
        },
    };
    // TOML integers are i64: a seed above i64::MAX has no TOML form.
    toml::Table::try_from(file).map_err(|e| SceneError::invalid(path, "settings", e.to_string()))
}

fn camera(c: &Camera) -> CameraSpec {
    match *c {
        Camera::LookAt {
            eye,
            target,
            up,
            fovy_deg,
            near,
            far,
        } => CameraSpec {
            eye: Some(eye.to_array()),
            target: Some(target.to_array()),
            up: Some(up.to_array()),
            fovy: Some(fovy_deg),
            near: Some(near),
            far: Some(far),
            ..CameraSpec::default()
        },
        Camera::Matrices { view, projection } => CameraSpec {
            view: Some(view.to_cols_array()),
            projection: Some(projection.to_cols_array()),
            ..CameraSpec::default()
        },
    }
}

fn light(l: &Light) -> LightSpec {
    let (spot_exponent, spot_falloff, spot_inner_cutoff) = match l.spot.falloff {
        SpotFalloff::Exponent => (Some(l.spot.exponent), None, None),
        SpotFalloff::Smooth { inner_deg } => (None, Some(SpotFalloffSpec::Gltf), Some(inner_deg)),
    };
    let a = &l.attenuation;
    LightSpec {
        name: l.name.clone(),
        enabled: Some(l.enabled),
        ambient: Some(l.ambient.to_array()),
        diffuse: Some(l.diffuse.to_array()),
        specular: Some(l.specular.to_array()),
        position: Some(l.position.to_array()),
        space: Some(l.space),
        attenuation: Some([a.constant, a.linear, a.quadratic]),
        spot_direction: Some(l.spot.direction.to_array()),
        spot_cutoff: Some(l.spot.cutoff_deg),
        spot_exponent,
        spot_falloff,
        spot_inner_cutoff,
    }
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
