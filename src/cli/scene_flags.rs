//! `--set PATH=VALUE`, accepted by every command that loads a scene, and the one function that
//! loads a scene with them. An override the scene does not accept is a usage error (exit 2 with
//! the subcommand's usage line), naming the argument and the field; an error of the scene file
//! itself stays the file's (exit 1).

use std::path::Path;

use clap::Args;
use illum::scene::{self, Scene, SceneError, SceneOverride};

use super::values;

#[derive(Debug, Clone, Default, Args)]
pub struct SetFlags {
    /// Change one key of the scene before it is loaded and validated, as the scene file spells
    /// it (docs/scene-format.md): camera.fovy=30, light[0].position=[0,1,0,1], render.spp=8,
    /// materials.NAME.shininess=20, object[1].mesh.stacks=8. Repeatable. For OBJ and glTF
    /// scenes: keys under camera, light, light_model and render.
    #[arg(long = "set", value_name = "PATH=VALUE", value_parser = parse_override)]
    pub set: Vec<SceneOverride>,
}

fn parse_override(s: &str) -> Result<SceneOverride, String> {
    s.parse()
}

impl SetFlags {
    /// The scene at `path` (or the built-in scene when `None`) with these overrides; an
    /// override's error is a usage error of subcommand `sub` (`None`: `illum` alone).
    pub fn load(&self, sub: Option<&str>, path: Option<&Path>) -> anyhow::Result<Scene> {
        let loaded = match path {
            Some(p) => scene::load_scene_with(p, &self.set),
            None => scene::default_scene_with(&self.set),
        };
        loaded.map_err(|e| match e {
            SceneError::Override { .. } => {
                values::usage_error(sub, clap::error::ErrorKind::ValueValidation, e.to_string())
                    .into()
            }
            e => e.into(),
        })
    }
}
