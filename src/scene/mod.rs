//! The scene model: plain data that both renderers read, and nothing that knows a backend.
//!
//! A [`Scene`] carries OpenGL 2.1's whole fixed-function lighting state (lights, front and back
//! materials, the light model) with OpenGL's defaults, the camera, the geometry and the render
//! settings. Scene files (TOML, OBJ/MTL, glTF) load into it; `raster` and `trace` render it.

mod animation;
mod camera;
mod color_material;
mod error;
mod features;
mod file;
pub mod gltf_import;
mod light;
mod light_model;
mod material;
mod mesh;
pub mod metal_roughness;
pub mod obj;
mod object;
pub mod presets;
pub mod primitives;
mod raster_state;
mod settings;
mod summary;
pub mod teapot;
pub mod texture;
pub mod validate;

pub use animation::{Animation, CameraPath, Keyframe, Orbit};
pub use camera::Camera;
pub use color_material::{ColorMaterial, ColorMaterialFace, ColorMaterialMode};
pub use error::SceneError;
pub use features::SceneFeatures;
pub use file::{
    DEFAULT_SCENE_TOML, SaveError, SceneOverride, default_scene, default_scene_with, frame_bounds,
    load_scene, load_scene_with, parse_scene, parse_scene_with, read_scene_text, save_scene,
    scene_from_obj, scene_to_toml,
};
pub use gltf_import::load_gltf;
pub use light::{Attenuation, Light, LightKind, LightSpace, ResolvedLight, Spot, SpotFalloff};
pub use light_model::{ColorControl, LightModel, SpecularModel};
pub use material::{FacedMaterial, Material};
pub use mesh::Mesh;
pub use metal_roughness::MetalRoughness;
pub use obj::{ObjShape, load_obj};
pub use object::{FlatSource, Object, Shading};
pub use presets::{preset, preset_names};
pub use raster_state::{CullFace, FrontFace};
pub use settings::RenderSettings;
pub use summary::{EnergyNote, energy_notes, summary};
pub use teapot::teapot;
pub use validate::{validate, validate_settings};

/// Everything needed to render one image, locally or globally.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Scene {
    /// Shown in logs and reports; the file stem when loaded from a file.
    pub name: String,
    pub camera: Camera,
    pub lights: Vec<Light>,
    pub light_model: LightModel,
    pub objects: Vec<Object>,
    pub settings: RenderSettings,
    /// A camera path and frame range (`[animation]`), for `illum render --frames`.
    pub animation: Option<Animation>,
}

impl Scene {
    pub fn features(&self) -> SceneFeatures {
        SceneFeatures::of(self)
    }

    /// Enabled lights only: disabled lights never reach a renderer.
    pub fn enabled_lights(&self) -> impl Iterator<Item = &Light> {
        self.lights.iter().filter(|l| l.enabled)
    }
}
