//! Writing a [`Scene`] as a native TOML scene file that loads back to the same scene.
//!
//! The scene model is turned into the file schema ([`SceneFile`]) with every value given
//! explicitly, so no default of the loader is relied on, and serialised by `toml`, which
//! writes each number in the shortest form that parses back to the same `f64`; every `f32`
//! widens to `f64` exactly, so every value loads back bit for bit. The model keeps no record
//! of where a mesh came from (a built-in kind, an OBJ shape, a glTF primitive), so meshes are
//! written as `kind = "triangles"` tables holding the mesh itself; textures are referenced by
//! their image file, made absolute so the saved file can live in any folder.

use std::io::Write;
use std::path::{Path, PathBuf};

use glam::Mat4;

use super::input::Input;
use super::schema::{
    AnimationSpec, CameraSpec, ColorMaterialSpec, KeyframeSpec, LightModelSpec, LightSpec,
    MaterialRef, MaterialSpec, MeshSpec, MetalRoughnessSpec, ObjectSpec, OrbitSpec, RenderSpec,
    SceneFile, SpotFalloffSpec, TextureSpec,
};
use crate::image::{ImageError, write_atomic};
use crate::scene::animation::{Animation, CameraPath};
use crate::scene::texture::Texture;
use crate::scene::{Camera, Light, Material, Mesh, Object, Scene, SpotFalloff};

/// Why a scene could not be saved.
#[derive(Debug, thiserror::Error)]
pub enum SaveError {
    /// The scene has something the TOML format cannot hold.
    #[error("{}: cannot save `{field}`: {message}", path.display())]
    Unrepresentable {
        path: PathBuf,
        field: String,
        message: String,
    },
    #[error(transparent)]
    Write(#[from] ImageError),
}

/// Writes `scene` to `path` as TOML, atomically (a temporary beside it, renamed over it).
pub fn save_scene(scene: &Scene, path: &Path) -> Result<(), SaveError> {
    let text = scene_to_toml(scene, path)?;
    write_atomic(path, |w| {
        w.write_all(text.as_bytes())
            .map_err(|source| ImageError::Io {
                path: path.to_path_buf(),
                action: "write",
                source,
            })
    })?;
    Ok(())
}

/// The TOML text of `scene`; `path` (where it will be written) names the file in errors.
pub fn scene_to_toml(scene: &Scene, path: &Path) -> Result<String, SaveError> {
    let unrepresentable = |field: String, message: String| SaveError::Unrepresentable {
        path: path.to_path_buf(),
        field,
        message,
    };
    let objects = scene
        .objects
        .iter()
        .enumerate()
        .map(|(i, o)| {
            object_spec(o, &format!("objects[{i}]")).map_err(|(f, m)| unrepresentable(f, m))
        })
        .collect::<Result<_, _>>()?;
    let file = SceneFile {
        name: Some(scene.name.clone()),
        camera: Some(camera_spec(&scene.camera)),
        lights: scene.lights.iter().map(light_spec).collect(),
        light_model: Some(light_model_spec(scene)),
        materials: Default::default(),
        objects,
        render: Some(render_spec(scene)),
        animation: scene.animation.as_ref().map(animation_spec),
    };
    let text =
        toml::to_string(&file).map_err(|e| unrepresentable("scene".into(), e.to_string()))?;
    let limit = Input::SceneToml.limit();
    if text.len() as u64 > limit {
        return Err(unrepresentable(
            "objects".into(),
            format!(
                "its meshes take {} as TOML, over the {} a scene file may have",
                super::input::size_text(text.len() as u64),
                super::input::size_text(limit)
            ),
        ));
    }
    Ok(text)
}

pub(super) fn camera_spec(camera: &Camera) -> CameraSpec {
    match *camera {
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

pub(super) fn light_spec(l: &Light) -> LightSpec {
    let (falloff, inner, exponent) = match l.spot.falloff {
        SpotFalloff::Exponent => (SpotFalloffSpec::Opengl, None, Some(l.spot.exponent)),
        // The loader refuses an exponent with glTF's falloff and sets it to 0.
        SpotFalloff::Smooth { inner_deg } => (SpotFalloffSpec::Gltf, Some(inner_deg), None),
    };
    LightSpec {
        name: l.name.clone(),
        enabled: Some(l.enabled),
        ambient: Some(l.ambient.to_array()),
        diffuse: Some(l.diffuse.to_array()),
        specular: Some(l.specular.to_array()),
        position: Some(l.position.to_array()),
        space: Some(l.space),
        attenuation: Some([
            l.attenuation.constant,
            l.attenuation.linear,
            l.attenuation.quadratic,
        ]),
        spot_direction: Some(l.spot.direction.to_array()),
        spot_cutoff: Some(l.spot.cutoff_deg),
        spot_exponent: exponent,
        spot_falloff: Some(falloff),
        spot_inner_cutoff: inner,
    }
}

/// An error as (field, message), named by the caller's file.
type FieldError = (String, String);

fn object_spec(o: &Object, at: &str) -> Result<ObjectSpec, FieldError> {
    let front = material_spec(&o.material.front, &format!("{at}.material.front"))?;
    let back = (o.material.back != o.material.front)
        .then(|| material_spec(&o.material.back, &format!("{at}.material.back")))
        .transpose()?;
    Ok(ObjectSpec {
        name: Some(o.name.clone()),
        mesh: mesh_spec(&o.mesh),
        material: Some(MaterialRef::Inline(Box::new(front))),
        back_material: back.map(|b| MaterialRef::Inline(Box::new(b))),
        translate: None,
        rotate: None,
        scale: None,
        matrix: (o.transform != Mat4::IDENTITY).then(|| o.transform.to_cols_array()),
        shading: o.shading,
    })
}

fn mesh_spec(mesh: &Mesh) -> MeshSpec {
    MeshSpec::Triangles {
        positions: mesh.positions.iter().map(|p| p.to_array()).collect(),
        normals: mesh.normals.iter().map(|n| n.to_array()).collect(),
        uvs: mesh
            .uvs
            .as_ref()
            .map(|uvs| uvs.iter().map(|uv| uv.to_array()).collect()),
        colors: mesh
            .colors
            .as_ref()
            .map(|c| c.iter().map(|c| c.to_array()).collect()),
        indices: mesh.indices.clone(),
    }
}

fn material_spec(m: &Material, at: &str) -> Result<MaterialSpec, FieldError> {
    let textures = m.textures.as_deref();
    let texture = |t: Option<&Texture>, key: &str| -> Result<Option<TextureSpec>, FieldError> {
        t.map(|t| texture_spec(t, &format!("{at}.textures.{key}")))
            .transpose()
    };
    Ok(MaterialSpec {
        preset: None,
        ambient: Some(m.ambient.to_array()),
        diffuse: Some(m.diffuse.to_array()),
        specular: Some(m.specular.to_array()),
        emission: Some(m.emission.to_array()),
        shininess: Some(m.shininess),
        alpha: Some(m.alpha),
        metal_roughness: m.metal_roughness.map(|mr| MetalRoughnessSpec {
            base_color: Some(mr.base_color.to_array()),
            metallic: Some(mr.metallic),
            roughness: Some(mr.roughness),
            specular: Some(mr.specular),
        }),
        texture: texture(textures.and_then(|t| t.diffuse.as_ref()), "diffuse")?,
        emission_texture: texture(textures.and_then(|t| t.emission.as_ref()), "emission")?,
        opacity_texture: texture(textures.and_then(|t| t.opacity.as_ref()), "opacity")?,
        texture_env: textures.map(|t| t.env),
        alpha_cutoff: textures.and_then(|t| t.alpha_cutoff),
    })
}

fn texture_spec(t: &Texture, at: &str) -> Result<TextureSpec, FieldError> {
    if t.uv_set != 0 {
        return Err((
            format!("{at}.uv_set"),
            format!("the texture reads UV set {}; a TOML mesh has one", t.uv_set),
        ));
    }
    if t.uv_rotation != 0.0 {
        return Err((
            format!("{at}.rotation"),
            "the texture matrix has a rotation (glTF's KHR_texture_transform); a TOML texture \
             has scale and offset only"
                .into(),
        ));
    }
    let file = std::path::absolute(&t.image.source).map_err(|e| {
        (
            format!("{at}.file"),
            format!("{}: {e}", t.image.source.display()),
        )
    })?;
    Ok(TextureSpec {
        file,
        mag_filter: Some(t.sampler.mag_filter),
        min_filter: Some(t.sampler.min_filter),
        wrap: None,
        wrap_s: Some(t.sampler.wrap_s),
        wrap_t: Some(t.sampler.wrap_t),
        scale: Some(t.uv_scale),
        offset: Some(t.uv_offset),
    })
}

pub(super) fn light_model_spec(scene: &Scene) -> LightModelSpec {
    let lm = &scene.light_model;
    LightModelSpec {
        ambient: Some(lm.ambient.to_array()),
        local_viewer: Some(lm.local_viewer),
        two_sided: Some(lm.two_sided),
        specular_model: Some(lm.specular_model),
        lighting: Some(lm.lighting),
        color_control: Some(lm.color_control),
    }
}

pub(super) fn render_spec(scene: &Scene) -> RenderSpec {
    let s = &scene.settings;
    RenderSpec {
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
    }
}

fn animation_spec(a: &Animation) -> AnimationSpec {
    let (orbit, keyframes) = match &a.path {
        CameraPath::Orbit(o) => (
            Some(OrbitSpec {
                centre: Some(o.centre.to_array()),
                axis: Some(o.axis.to_array()),
                radius: o.radius,
                degrees_per_frame: Some(o.degrees_per_frame),
                frames_per_turn: None,
            }),
            Vec::new(),
        ),
        CameraPath::Keyframes(keys) => (
            None,
            keys.iter()
                .map(|k| KeyframeSpec {
                    // A keyframe given in seconds goes back in seconds (its frame follows).
                    frame: k.time.is_none().then_some(k.frame),
                    time: k.time,
                    eye: Some(k.eye.to_array()),
                    target: Some(k.target.to_array()),
                    up: Some(k.up.to_array()),
                    fovy: Some(k.fovy_deg),
                })
                .collect(),
        ),
    };
    let (frames, seconds) = match a.time_range {
        None => (Some((a.first_frame, a.frame_count)), None),
        Some(range) => (None, Some(range)),
    };
    AnimationSpec {
        fps: a.fps,
        first_frame: frames.map(|f| f.0),
        frame_count: frames.map(|f| f.1),
        start_time: seconds.map(|s| s.0),
        end_time: seconds.map(|s| s.1),
        orbit,
        keyframes,
    }
}
