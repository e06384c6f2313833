//! A scene on the GPU: lights (enabled ones only, in eye space) and per-object matrices and
//! materials in storage buffers, and each object's vertices and indices, arranged for its
//! shading mode. Matrices are composed in `f64` and rounded once.

use std::sync::Arc;

use ash::vk;
use glam::{DMat3, DMat4, DVec3, Mat4};

use super::context::Context;
use super::cull::HiddenFaces;
use super::cull_state::Culling;
use super::error::RasterError;
use super::memory::Buffer;
use super::mesh_cache::MeshBuffers;
use super::variant::Variant;
use crate::scene::{ColorMaterial, Material, Mesh, Object, Scene};
use crate::shading::EyeLight;

/// Floats per light in the shader's `Light` struct (six vec4).
pub const LIGHT_FLOATS: usize = 24;
/// Floats per object in the shader's `Object` struct (three mat4, two materials of four vec4,
/// the uvec4 whose x is the object's first light, y its first lit vertex, see `prelit.rs`).
pub const OBJECT_FLOATS: usize = 3 * 16 + 2 * 16 + 4;

/// GL clip space (y up, z in [-w, w]) to Vulkan's (y down, z in [0, w]): the image then shows
/// what OpenGL shows, row 0 at the top, with the same window-space winding and depth values.
pub fn gl_to_vulkan_clip() -> DMat4 {
    DMat4::from_cols_array(&[
        1.0, 0.0, 0.0, 0.0, //
        0.0, -1.0, 0.0, 0.0, //
        0.0, 0.0, 0.5, 0.0, //
        0.0, 0.0, 0.5, 1.0,
    ])
}

/// The shader's `Light` for each enabled light, in eye space.
pub fn pack_lights(scene: &Scene) -> Vec<f32> {
    let view = scene.camera.view().as_dmat4();
    let mut out = Vec::new();
    for light in scene.enabled_lights() {
        let e = EyeLight::from_light(light, view);
        // Without a cone every direction passes (cos ≥ -2) with exponent 0: a factor of 1.
        // glTF's smooth falloff is sent as (cos cutoff, -scale): a negative exponent slot.
        let (cos_cutoff, exponent) = if !light.is_spot() {
            (-2.0, 0.0)
        } else if let Some((cos_out, scale)) = light.spot.smooth_cone() {
            (cos_out, -scale)
        } else {
            (e.spot_cutoff_deg.to_radians().cos(), e.spot_exponent)
        };
        let vec4 = |v: DVec3, w: f64| [v.x, v.y, v.z, w];
        let rows = [
            shader_position(e.position),
            vec4(e.ambient, 1.0),
            vec4(e.diffuse, 1.0),
            vec4(e.specular, 1.0),
            vec4(e.spot_direction, cos_cutoff),
            vec4(e.attenuation, exponent),
        ];
        out.extend(rows.iter().flatten().map(|&x| x as f32));
    }
    out
}

/// Point lights farther from the eye than this go to the shader in homogeneous form.
const FAR_LIGHT: f64 = 1e30;

/// A light's eye-space position as the shader takes it: a unit direction (`w = 0`) or a point
/// `(xyz, 1)` as they are, a point beyond [`FAR_LIGHT`] (up to 1e83 after `xyz / w`) as
/// `(xyz, 1)` scaled to a largest coordinate of 1, with `w` kept a normal f32 number.
fn shader_position(p: glam::DVec4) -> [f64; 4] {
    let far = p.truncate().abs().max_element();
    if p.w == 0.0 || far <= FAR_LIGHT {
        return p.to_array();
    }
    let q = p / far;
    [q.x, q.y, q.z, q.w.max(f32::MIN_POSITIVE as f64)]
}

fn pack_material(m: &Material, out: &mut Vec<f32>) {
    let v = |c: glam::Vec3, w: f32| [c.x, c.y, c.z, w];
    out.extend(v(m.ambient, 1.0));
    out.extend(v(m.diffuse, m.alpha));
    out.extend(v(m.specular, m.shininess));
    out.extend(v(m.emission, 1.0));
}

/// How normals reach the lighting equation: `GL_NORMALIZE` and `GL_RESCALE_NORMAL`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NormalState {
    pub normalize: bool,
    pub rescale: bool,
}

/// The shader's normal matrix. With `GL_NORMALIZE` (illum's default) the inverse transpose of
/// the modelview's 3x3, scaled so that its largest entry is 1 (the shader normalises anyway,
/// and this keeps tiny or huge scene scales in range), and entry (3, 3) = 1 tells the shader
/// to normalise. Without it, OpenGL 2.1 §2.11.3's exact matrix, times the rescale factor
/// `f = 1/sqrt(m31² + m32² + m33²)` (the third row of the inverse modelview's 3x3) under
/// `GL_RESCALE_NORMAL`, and entry (3, 3) = 0: the shader then lights with the normal as it is.
fn normal_matrix(modelview: DMat4, normals: NormalState) -> DMat4 {
    let inverse = DMat3::from_mat4(modelview).inverse();
    let n = inverse.transpose();
    if !normals.normalize {
        let f = if normals.rescale {
            1.0 / inverse.row(2).length()
        } else {
            1.0
        };
        let mut m = DMat4::from_mat3(n * f);
        m.w_axis.w = 0.0;
        return m;
    }
    let largest = n.to_cols_array().iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let n = if largest > 0.0 && largest.is_finite() {
        n * (1.0 / largest)
    } else {
        n
    };
    DMat4::from_mat3(n)
}

/// Model → GL clip space (before [`gl_to_vulkan_clip`]), composed in `f64`.
pub fn model_view_projection(object: &Object, view: DMat4, projection: DMat4) -> DMat4 {
    projection * view * object.transform.as_dmat4()
}

/// The shader's `Object` for one object, whose lights start at row `first_light` of the
/// lights buffer (see `light_reach`).
pub fn pack_object(
    object: &Object,
    view: DMat4,
    projection: DMat4,
    normals: NormalState,
    first_light: u32,
    out: &mut Vec<f32>,
) {
    let modelview = view * object.transform.as_dmat4();
    let mvp = gl_to_vulkan_clip() * projection * modelview;
    for m in [modelview, mvp, normal_matrix(modelview, normals)] {
        out.extend(m.to_cols_array().iter().map(|&x| x as f32));
    }
    pack_material(&object.material.front, out);
    pack_material(&object.material.back, out);
    // A uvec4 in a float buffer: the bits travel unchanged.
    out.extend([first_light, 0, 0, 0].map(f32::from_bits));
}

/// `pc.color_material`: the mode in bits 0-2, bit 3 when the front material tracks the vertex
/// colour, bit 4 for the back one; 0 (no face) when colour material is off, which only the
/// unlit variant, showing the colours as they are, then reads.
pub fn color_material_code(cm: Option<ColorMaterial>) -> u32 {
    let Some(cm) = cm else { return 0 };
    let front = if cm.affects(true) { 8 } else { 0 };
    let back = if cm.affects(false) { 16 } else { 0 };
    cm.mode_code() | front | back
}

/// Checks what the GPU would otherwise read out of bounds.
pub fn check_mesh(scene: &Scene, index: usize, mesh: &Mesh) -> Result<(), RasterError> {
    let err = |field: String, message: String| RasterError::Scene {
        scene: scene.name.clone(),
        field,
        message,
    };
    if mesh.normals.len() != mesh.positions.len() {
        return Err(err(
            format!("objects[{index}].mesh.normals"),
            format!(
                "{} normals for {} positions",
                mesh.normals.len(),
                mesh.positions.len()
            ),
        ));
    }
    if let Some(colors) = &mesh.colors
        && colors.len() != mesh.positions.len()
    {
        return Err(err(
            format!("objects[{index}].mesh.colors"),
            format!(
                "{} colours for {} positions",
                colors.len(),
                mesh.positions.len()
            ),
        ));
    }
    let n = mesh.positions.len() as u32;
    if let Some(t) = mesh.indices.iter().position(|t| t.iter().any(|&i| i >= n)) {
        return Err(err(
            format!("objects[{index}].mesh.indices[{t}]"),
            format!("index out of range for {n} vertices: {:?}", mesh.indices[t]),
        ));
    }
    Ok(())
}

pub(crate) struct GpuObject {
    pub variant: Variant,
    /// The front material's diffuse texture and the set 1 that binds it, when it has one.
    pub texture: Option<(Arc<super::texture::GpuTexture>, vk::DescriptorSet)>,
    /// The front material's opacity texture and the set 2 that binds it, when it has one.
    pub opacity: Option<(Arc<super::texture::GpuTexture>, vk::DescriptorSet)>,
    /// `pc.texture_env` (see `texture::env_code`).
    pub texture_env: u32,
    /// `pc.alpha_cutoff`: the front material's cut-out, -1 without one.
    pub alpha_cutoff: f32,
    pub hidden: HiddenFaces,
    /// The scene's culling composed with `hidden`.
    pub culling: Culling,
    /// Vertices and indices, shared with the renderer's mesh cache.
    pub mesh: Arc<MeshBuffers>,
    /// Indices drawn: all of `mesh`'s, or 0 when a cut-out leaves nothing.
    pub index_count: u32,
    /// The lights that can reach the object, from its `first_light` on.
    pub light_count: u32,
    /// Its draws: one for the whole object, or (Phong with several lights) consecutive
    /// ranges of its indices, each with the lights that reach it (see `cluster_lights`).
    pub draws: Vec<super::cluster_lights::LightDraw>,
    /// The compute pass's workgroups for a PRELIT object that leaves clusters out (see
    /// `culled_clusters`); `None`: all of its vertices.
    pub lit_groups: Option<Vec<(u32, u32)>>,
}

/// A scene uploaded once and drawable many times by the [`super::Renderer`] that made it.
pub struct GpuScene {
    pub(crate) ctx: Arc<Context>,
    /// Bound through the descriptor set; kept alive here.
    /// Every object's run of lights (see `light_reach`).
    pub(crate) _lights: Buffer,
    pub(crate) _objects_buffer: Buffer,
    pub(crate) objects: Vec<GpuObject>,
    pub(crate) descriptor_pool: vk::DescriptorPool,
    pub(crate) descriptor_set: vk::DescriptorSet,
    /// The compute pass that lights the PRELIT objects' vertices before each frame's draws.
    pub(crate) prelit: Option<super::prelit::PrelitPass>,
    pub(crate) global_ambient: [f32; 4],
    /// `pc.color_material` (see [`color_material_code`]).
    pub(crate) color_material: u32,
    pub(crate) width: u32,
    pub(crate) height: u32,
    pub(crate) background: [f32; 4],
    pub(crate) view: Mat4,
}

impl GpuScene {
    /// The shader variant of each object, by name (e.g. `gouraud+specular`).
    pub fn variant_names(&self) -> Vec<String> {
        self.objects.iter().map(|o| o.variant.name()).collect()
    }

    /// Which faces each object culls (hidden by the object itself).
    pub fn hidden_faces(&self) -> Vec<HiddenFaces> {
        self.objects.iter().map(|o| o.hidden).collect()
    }

    /// How many lights each object is lit by: those that can reach it.
    pub fn lights_per_object(&self) -> Vec<u32> {
        self.objects.iter().map(|o| o.light_count).collect()
    }

    /// Each object's draws: a range of its indices and the run of lights it is lit with
    /// (one draw with all of the object's lights unless its clusters need fewer, or some of
    /// its clusters are left out as culled).
    pub fn light_draws(&self) -> Vec<Vec<super::cluster_lights::LightDraw>> {
        self.objects.iter().map(|o| o.draws.clone()).collect()
    }

    /// Each object's index count (what a draw of the whole object covers).
    pub fn index_counts(&self) -> Vec<u32> {
        self.objects.iter().map(|o| o.index_count).collect()
    }

    /// The compute lighting pass's workgroups (runs of first and count) for each object whose
    /// left-out clusters it skips (see `RasterOptions::cull_clusters`); `None`: every vertex,
    /// or not lit by the pass.
    pub fn compute_lit_groups(&self) -> Vec<Option<Vec<(u32, u32)>>> {
        self.objects.iter().map(|o| o.lit_groups.clone()).collect()
    }

    /// How many objects the compute pass lights (their variants are PRELIT); the others are
    /// lit in the vertex or fragment stage.
    pub fn compute_lit_objects(&self) -> usize {
        self.objects.iter().filter(|o| o.variant.prelit()).count()
    }

    pub fn variants(&self) -> Vec<Variant> {
        self.objects.iter().map(|o| o.variant).collect()
    }

    pub fn triangle_count(&self) -> usize {
        self.objects
            .iter()
            .map(|o| o.index_count as usize / 3)
            .sum()
    }
}

impl Drop for GpuScene {
    fn drop(&mut self) {
        // SAFETY: frames wait for their fence, so the pool is idle; sets go with the pool.
        unsafe {
            self.ctx
                .device
                .destroy_descriptor_pool(self.descriptor_pool, None)
        };
    }
}
