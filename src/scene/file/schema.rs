//! The native TOML scene file as serde sees it: every table denies unknown keys, so a typo is
//! an error rather than a silent default. Absent keys are `None` here and take OpenGL's
//! defaults when the file is turned into a [`Scene`](crate::scene::Scene) (see `build.rs`).
//! `docs/scene-format.md` documents every key. The plain tables also serialise, for the TOML
//! form of a loaded scene that `--set` overrides act on (`model_toml`).

use std::collections::BTreeMap;
use std::fmt;
use std::path::PathBuf;

use serde::de::{self, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Serialize, Serializer};

use crate::scene::texture::{MagFilter, MinFilter, TexEnv, Wrap};
use crate::scene::{
    ColorControl, ColorMaterial, ColorMaterialFace, ColorMaterialMode, CullFace, FlatSource,
    FrontFace, LightSpace, Shading, SpecularModel,
};

pub type Rgb = [f32; 3];

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    pub name: Option<String>,
    pub camera: Option<CameraSpec>,
    #[serde(default, rename = "light", skip_serializing_if = "Vec::is_empty")]
    pub lights: Vec<LightSpec>,
    pub light_model: Option<LightModelSpec>,
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub materials: BTreeMap<String, MaterialSpec>,
    #[serde(default, rename = "object", skip_serializing_if = "Vec::is_empty")]
    pub objects: Vec<ObjectSpec>,
    pub render: Option<RenderSpec>,
    pub animation: Option<AnimationSpec>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    pub eye: Option<[f32; 3]>,
    pub target: Option<[f32; 3]>,
    pub up: Option<[f32; 3]>,
    pub fovy: Option<f32>,
    pub near: Option<f32>,
    pub far: Option<f32>,
    /// Column-major world → eye matrix; needs `projection` too.
    pub view: Option<[f32; 16]>,
    /// Column-major eye → clip matrix; needs `view` too.
    pub projection: Option<[f32; 16]>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LightSpec {
    pub name: Option<String>,
    pub enabled: Option<bool>,
    pub ambient: Option<Rgb>,
    pub diffuse: Option<Rgb>,
    pub specular: Option<Rgb>,
    pub position: Option<[f32; 4]>,
    pub space: Option<LightSpace>,
    /// `[constant, linear, quadratic]`.
    pub attenuation: Option<[f32; 3]>,
    pub spot_direction: Option<[f32; 3]>,
    pub spot_cutoff: Option<f32>,
    pub spot_exponent: Option<f32>,
    pub spot_falloff: Option<SpotFalloffSpec>,
    /// Degrees; glTF's inner cone angle, only with `spot_falloff = "gltf"`.
    pub spot_inner_cutoff: Option<f32>,
}

/// `spot_falloff = "opengl"` (`cos^exponent`, the default) or `"gltf"` (KHR_lights_punctual's
/// smooth cone from `spot_inner_cutoff` to `spot_cutoff`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SpotFalloffSpec {
    Opengl,
    Gltf,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LightModelSpec {
    pub ambient: Option<Rgb>,
    pub local_viewer: Option<bool>,
    pub two_sided: Option<bool>,
    pub specular_model: Option<SpecularModel>,
    pub lighting: Option<bool>,
    pub color_control: Option<ColorControl>,
}

/// A material: a preset (or OpenGL's defaults) with any of its values overridden.
#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    pub preset: Option<String>,
    pub ambient: Option<Rgb>,
    pub diffuse: Option<Rgb>,
    pub specular: Option<Rgb>,
    pub emission: Option<Rgb>,
    pub shininess: Option<f32>,
    pub alpha: Option<f32>,
    /// glTF's metallic-roughness definition; the Phong keys default to its mapping.
    pub metal_roughness: Option<MetalRoughnessSpec>,
    /// The diffuse (base colour) texture, sRGB.
    pub texture: Option<TextureSpec>,
    /// Multiplies `emission`, sRGB.
    pub emission_texture: Option<TextureSpec>,
    /// Its red channel multiplies alpha, linear.
    pub opacity_texture: Option<TextureSpec>,
    pub texture_env: Option<TexEnv>,
    pub alpha_cutoff: Option<f32>,
}

/// `metal_roughness = { base_color = [..], metallic = .., roughness = .., specular = .. }`;
/// absent keys take glTF's defaults (1, 1, 1, and 1 for KHR_materials_specular's factor).
#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MetalRoughnessSpec {
    pub base_color: Option<Rgb>,
    pub metallic: Option<f32>,
    pub roughness: Option<f32>,
    pub specular: Option<f32>,
}

/// `texture = { file = "wood.png", min_filter = "linear-mipmap-linear", wrap = "repeat" }`;
/// keys left out take OpenGL's defaults.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TextureSpec {
    pub file: PathBuf,
    pub mag_filter: Option<MagFilter>,
    pub min_filter: Option<MinFilter>,
    /// Both `wrap_s` and `wrap_t`.
    pub wrap: Option<Wrap>,
    pub wrap_s: Option<Wrap>,
    pub wrap_t: Option<Wrap>,
    /// `st = uv · scale + offset` (the texture matrix).
    pub scale: Option<[f32; 2]>,
    pub offset: Option<[f32; 2]>,
}

/// `material = "name"` (a `[materials.NAME]` table or a preset) or an inline material table.
#[derive(Debug, Clone)]
pub enum MaterialRef {
    Named(String),
    /// Boxed: with its texture tables a spec is much larger than a name.
    Inline(Box<MaterialSpec>),
}

impl<'de> Deserialize<'de> for MaterialRef {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = MaterialRef;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a material name or a material table")
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<MaterialRef, E> {
                Ok(MaterialRef::Named(s.to_owned()))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<MaterialRef, A::Error> {
                MaterialSpec::deserialize(de::value::MapAccessDeserializer::new(map))
                    .map(|spec| MaterialRef::Inline(Box::new(spec)))
            }
        }
        d.deserialize_any(V)
    }
}

impl Serialize for MaterialRef {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            MaterialRef::Named(name) => s.serialize_str(name),
            MaterialRef::Inline(spec) => spec.serialize(s),
        }
    }
}

/// Which mesh an object draws: `mesh = { kind = "sphere", stacks = 32, ... }`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum MeshSpec {
    Sphere {
        stacks: Option<u32>,
        slices: Option<u32>,
        radius: Option<f32>,
        /// Polar angle (degrees from +y) where the surface starts: > 0 opens a hole on top.
        theta_min: Option<f32>,
    },
    Icosphere {
        subdivisions: Option<u32>,
        radius: Option<f32>,
    },
    Plane {
        cells_x: Option<u32>,
        cells_z: Option<u32>,
        size: Option<f32>,
    },
    Cube {
        size: Option<f32>,
    },
    Cylinder {
        segments: Option<u32>,
        radius: Option<f32>,
        height: Option<f32>,
        capped: Option<bool>,
    },
    Teapot {
        divisions: Option<u32>,
    },
    Obj {
        file: PathBuf,
        use_mtl: Option<bool>,
        crease: Option<f32>,
    },
    /// The mesh itself, as the scene writer saves meshes it cannot name otherwise: one normal
    /// (and optionally one UV) per position, counter-clockwise index triples.
    Triangles {
        positions: Vec<[f32; 3]>,
        normals: Vec<[f32; 3]>,
        uvs: Option<Vec<[f32; 2]>>,
        /// Linear RGBA vertex colours, one per position (read through `color_material`).
        colors: Option<Vec<[f32; 4]>>,
        indices: Vec<[u32; 3]>,
    },
}

/// `rotate = { axis = [x, y, z], angle = deg }` or `rotate = { euler = [x, y, z] }` (degrees).
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RotateSpec {
    pub axis: Option<[f32; 3]>,
    pub angle: Option<f32>,
    pub euler: Option<[f32; 3]>,
}

/// `scale = 2.0` (uniform) or `scale = [x, y, z]`.
#[derive(Debug, Clone, Copy)]
pub struct Scale(pub [f32; 3]);

impl<'de> Deserialize<'de> for Scale {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Scale;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number or an array of three numbers")
            }
            fn visit_f64<E: de::Error>(self, x: f64) -> Result<Scale, E> {
                Ok(Scale([x as f32; 3]))
            }
            fn visit_i64<E: de::Error>(self, x: i64) -> Result<Scale, E> {
                Ok(Scale([x as f32; 3]))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Scale, A::Error> {
                <[f32; 3]>::deserialize(de::value::SeqAccessDeserializer::new(seq)).map(Scale)
            }
        }
        d.deserialize_any(V)
    }
}

impl Serialize for Scale {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.0.serialize(s)
    }
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    pub name: Option<String>,
    pub mesh: MeshSpec,
    pub material: Option<MaterialRef>,
    pub back_material: Option<MaterialRef>,
    pub translate: Option<[f32; 3]>,
    pub rotate: Option<RotateSpec>,
    pub scale: Option<Scale>,
    /// Column-major model → world matrix, instead of translate/rotate/scale.
    pub matrix: Option<[f32; 16]>,
    pub shading: Option<Shading>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RenderSpec {
    pub width: Option<u32>,
    pub height: Option<u32>,
    /// RGB or RGBA.
    pub background: Option<Vec<f32>>,
    pub shading: Option<Shading>,
    pub flat_source: Option<FlatSource>,
    /// `GL_CULL_FACE` on with this `glCullFace` mode; absent: off.
    pub cull_face: Option<CullFace>,
    pub front_face: Option<FrontFace>,
    pub normalize: Option<bool>,
    pub rescale_normal: Option<bool>,
    /// `GL_COLOR_MATERIAL`: a table `{ face = .., mode = .. }` (keys optional).
    pub color_material: Option<ColorMaterialSpec>,
    pub spp: Option<u32>,
    pub max_depth: Option<u32>,
    pub seed: Option<u64>,
    pub time_budget: Option<f64>,
    pub target_error: Option<f64>,
}

/// `color_material = { face = "front_and_back", mode = "ambient_and_diffuse" }`; absent keys
/// take OpenGL's defaults (those two).
#[derive(Debug, Default, Clone, Copy, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ColorMaterialSpec {
    pub face: Option<ColorMaterialFace>,
    pub mode: Option<ColorMaterialMode>,
}

impl ColorMaterialSpec {
    pub fn resolve(self) -> ColorMaterial {
        let d = ColorMaterial::default();
        ColorMaterial {
            face: self.face.unwrap_or(d.face),
            mode: self.mode.unwrap_or(d.mode),
        }
    }
}

/// `[animation]`: a frame range (in frames, or in seconds with `fps`) and either
/// `orbit = { .. }` or `[[animation.keyframe]]`s.
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AnimationSpec {
    pub fps: Option<f64>,
    pub first_frame: Option<u32>,
    pub frame_count: Option<u32>,
    pub start_time: Option<f64>,
    pub end_time: Option<f64>,
    pub orbit: Option<OrbitSpec>,
    #[serde(default, rename = "keyframe", skip_serializing_if = "Vec::is_empty")]
    pub keyframes: Vec<KeyframeSpec>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct OrbitSpec {
    pub centre: Option<[f32; 3]>,
    pub axis: Option<[f32; 3]>,
    pub radius: Option<f32>,
    pub degrees_per_frame: Option<f64>,
    pub frames_per_turn: Option<f64>,
}

/// Keys left out take the previous keyframe's value (the first's: the scene camera's). Exactly
/// one of `frame` and `time` (seconds, with the animation's `fps`).
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct KeyframeSpec {
    pub frame: Option<f32>,
    pub time: Option<f64>,
    pub eye: Option<[f32; 3]>,
    pub target: Option<[f32; 3]>,
    pub up: Option<[f32; 3]>,
    pub fovy: Option<f32>,
}
