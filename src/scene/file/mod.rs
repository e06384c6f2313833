//! Loading scenes from files: the native TOML format (`docs/scene-format.md`), Wavefront OBJ
//! as a whole scene, and the dispatch by extension. Every loaded scene passes
//! [`validate`](super::validate::validate) before it is returned.

mod animation;
mod convert;
pub(super) mod input;
mod locate;
mod model_toml;
mod overrides;
mod schema;
mod write;

use std::path::Path;
use std::sync::Arc;

use glam::{Vec3, Vec4};

use super::obj::load_obj;
use super::validate::validate;
use super::{Camera, Light, LightSpace, Object, Scene, SceneError};
pub use overrides::{SceneOverride, parse_scene_with};
pub use write::{SaveError, save_scene, scene_to_toml};

/// The embedded default scene: the notes' three materials on three spheres.
pub const DEFAULT_SCENE_TOML: &str = include_str!("../../../scenes/default.toml");

/// Loads a scene by its extension: `.toml` (native), `.obj` (the OBJ as a whole scene),
/// `.gltf` / `.glb` (glTF 2.0).
pub fn load_scene(path: impl AsRef<Path>) -> Result<Scene, SceneError> {
    let path = path.as_ref();
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let scene = match ext.as_str() {
        "toml" => {
            let text = read_scene_text(path)?;
            // parse_scene validates.
            return parse_scene(&text, path);
        }
        "obj" => scene_from_obj(path)?,
        "gltf" | "glb" => super::gltf_import::load_gltf(path)?,
        _ => {
            return Err(SceneError::invalid(
                path,
                "extension",
                format!(
                    "unknown scene file extension `{ext}` (expected .toml, .obj, .gltf or .glb)"
                ),
            ));
        }
    };
    validate(&scene, path)?;
    Ok(scene)
}

/// [`load_scene`] with `--set` overrides applied before validation (see [`SceneOverride`]):
/// to the whole file for `.toml`, to the camera, lights, light model and render settings for
/// OBJ and glTF. An override's error is [`SceneError::Override`], naming it.
pub fn load_scene_with(path: &Path, overrides: &[SceneOverride]) -> Result<Scene, SceneError> {
    if overrides.is_empty() {
        return load_scene(path);
    }
    let toml = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"));
    if toml {
        let text = read_scene_text(path)?;
        return parse_scene_with(&text, path, overrides);
    }
    overrides::override_model(load_scene(path)?, path, overrides)
}

/// [`default_scene`] with `--set` overrides applied to its TOML text.
pub fn default_scene_with(overrides: &[SceneOverride]) -> Result<Scene, SceneError> {
    parse_scene_with(
        DEFAULT_SCENE_TOML,
        Path::new("scenes/default.toml"),
        overrides,
    )
}

/// Reads a native TOML scene's text, refusing what is not a regular file or is over the TOML
/// limit (docs/scene-format.md, "Input limits") before reading it.
pub fn read_scene_text(path: &Path) -> Result<String, SceneError> {
    input::read_input_text(path, input::Input::SceneToml)
}

/// Parses native TOML scene text; `path` names the file in errors and relative paths in the
/// scene (OBJ files) resolve against its folder.
pub fn parse_scene(text: &str, path: &Path) -> Result<Scene, SceneError> {
    let file = parse_file(text, path)?;
    let scene = convert::scene_from_file(file, path)?;
    validate(&scene, path)?;
    Ok(scene)
}

/// The text as the schema reads it, before defaults, conversion and validation; errors carry the
/// line, column and key path.
fn parse_file(text: &str, path: &Path) -> Result<schema::SceneFile, SceneError> {
    toml::from_str(text).map_err(|e| {
        let offset = e.span().map(|s| s.start).unwrap_or(0);
        let (line, column) = locate::line_column(text, offset);
        let key = locate::key_path(text, e.span());
        let message = e.message().trim_end().to_owned();
        SceneError::Parse {
            path: path.to_path_buf(),
            line,
            column,
            message: if key.is_empty() {
                message
            } else {
                format!("`{key}`: {message}")
            },
        }
    })
}

/// The embedded `scenes/default.toml`: black plastic, brass and polished silver spheres under
/// one white point light, 512x512.
pub fn default_scene() -> Scene {
    parse_scene(DEFAULT_SCENE_TOML, Path::new("scenes/default.toml"))
        .expect("the embedded default scene loads (tested by scene_file tests)")
}

/// An OBJ file as a scene: one object per shape with its MTL material, a camera on +z framing
/// the bounds, and OpenGL's default `GL_LIGHT0` (white, from +z in eye space: a headlight).
pub fn scene_from_obj(path: &Path) -> Result<Scene, SceneError> {
    let shapes = load_obj(path)?;
    let objects: Vec<Object> = shapes
        .into_iter()
        .map(|s| Object {
            name: s.name,
            mesh: Arc::new(s.mesh),
            material: super::FacedMaterial::both(s.material.unwrap_or_default()),
            transform: glam::Mat4::IDENTITY,
            shading: None,
        })
        .collect();
    let bounds = objects
        .iter()
        .filter_map(|o| o.mesh.bounds())
        .reduce(|(a, b), (c, d)| (a.min(c), b.max(d)));
    let Some((lo, hi)) = bounds else {
        return Err(SceneError::Obj {
            path: path.to_path_buf(),
            message: "no geometry to show".into(),
        });
    };
    Ok(Scene {
        name: path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default(),
        camera: frame_bounds(lo, hi, 45.0),
        lights: vec![Light {
            space: LightSpace::Eye,
            position: Vec4::new(0.0, 0.0, 1.0, 0.0),
            ..Light::gl_light0()
        }],
        objects,
        ..Scene::default()
    })
}

/// A camera on the +z side of the box `lo..hi`, looking at its centre, with the bounding
/// sphere filling the vertical field of view `fovy_deg`.
pub fn frame_bounds(lo: Vec3, hi: Vec3, fovy_deg: f32) -> Camera {
    let centre = (lo + hi) / 2.0;
    let radius = ((hi - lo).length() / 2.0).max(1e-3);
    let distance = radius / (fovy_deg.to_radians() / 2.0).sin();
    Camera::LookAt {
        eye: centre + Vec3::Z * distance,
        target: centre,
        up: Vec3::Y,
        fovy_deg,
        near: (distance - radius) * 0.5,
        far: distance + 2.0 * radius,
    }
}
