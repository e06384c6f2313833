//! glTF 2.0 import (`.gltf` with embedded or external buffers, `.glb`) into a [`Scene`].
//!
//! What is read: the default scene's node tree (world transforms multiplied down the tree;
//! nodes sharing a mesh share its [`Mesh`](super::Mesh) through `Arc`), triangle primitives
//! (positions, normals — flat ones generated when missing, as glTF requires — `TEXCOORD_0`,
//! indices; strips and fans are unrolled), the first camera met in the tree,
//! KHR_lights_punctual lights, and materials mapped to OpenGL's model ([`pbr_to_phong`]), with
//! `extras.illum` for exact values, with base colour and emissive textures and the alpha
//! cut-out (`texture.rs`). What is ignored with a warning: other textures, skins, morph
//! targets, animations, vertex colours, point and line primitives, light `range`. The full
//! mapping is in docs/gltf-mapping.md.

mod data;
mod light;
mod material;
mod mesh;
mod texture;

use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use glam::{Mat4, Vec3};

use super::file::input::{Input, read_input};
use super::{Camera, ColorMaterial, FacedMaterial, Mesh, Object, Scene, SceneError};
pub use light::{GLTF_INTENSITY_PER_COLOUR, LUMENS_PER_WATT};
pub use material::{DIELECTRIC_F0, MIN_ALPHA, pbr_to_phong, shininess_from_roughness};

/// Loads a `.gltf` or `.glb` file. Errors name the file and the glTF field that is wrong.
pub fn load_gltf(path: &Path) -> Result<Scene, SceneError> {
    let is_glb = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("glb"));
    let kind = if is_glb { Input::Glb } else { Input::GltfJson };
    let bytes = read_input(path, kind)?;
    let doc = data::parse(path, &bytes)?;
    Importer {
        path,
        doc: &doc,
        meshes: HashMap::new(),
        materials: HashMap::new(),
        images: HashMap::new(),
        scene: Scene {
            name: path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default(),
            ..Scene::default()
        },
        camera: None,
    }
    .run()
}

struct Importer<'a> {
    path: &'a Path,
    doc: &'a data::Document<'a>,
    /// Converted primitives by (mesh, primitive) index: instancing shares them.
    meshes: HashMap<(usize, usize), Arc<super::Mesh>>,
    /// Converted materials and whether each is double-sided.
    materials: HashMap<usize, (FacedMaterial, bool)>,
    /// Decoded texture images, shared by the materials that use them.
    images: texture::ImageCache,
    scene: Scene,
    camera: Option<Camera>,
}

impl Importer<'_> {
    fn run(mut self) -> Result<Scene, SceneError> {
        let gltf = &self.doc.gltf;
        let roots: Vec<gltf::Node> = match gltf.default_scene().or_else(|| gltf.scenes().next()) {
            Some(scene) => scene.nodes().collect(),
            None => {
                // No scene: every node that is nobody's child is a root.
                let children: std::collections::HashSet<usize> = gltf
                    .nodes()
                    .flat_map(|n| n.children().map(|c| c.index()).collect::<Vec<_>>())
                    .collect();
                gltf.nodes()
                    .filter(|n| !children.contains(&n.index()))
                    .collect()
            }
        };
        for ignored in [
            (gltf.animations().len(), "animations"),
            (gltf.skins().len(), "skins"),
        ] {
            if ignored.0 > 0 {
                log::warn!(
                    "{}: {} {} ignored",
                    self.path.display(),
                    ignored.0,
                    ignored.1
                );
            }
        }
        let mut visited = vec![false; gltf.nodes().len()];
        // Depth-first, parents before children, in file order; an explicit stack so that a deep
        // chain of nodes cannot overflow the call stack.
        let mut stack: Vec<(gltf::Node, Mat4)> = roots
            .into_iter()
            .rev()
            .map(|n| (n, Mat4::IDENTITY))
            .collect();
        while let Some((node, parent)) = stack.pop() {
            let i = node.index();
            if std::mem::replace(&mut visited[i], true) {
                return Err(SceneError::invalid(
                    self.path,
                    format!("nodes[{i}]"),
                    "is reached twice: a node may have one parent and no cycles",
                ));
            }
            let world = parent * node_matrix(self.path, &node)?;
            self.visit(&node, world)?;
            let children: Vec<gltf::Node> = node.children().collect();
            stack.extend(children.into_iter().rev().map(|c| (c, world)));
        }
        if let Some(camera) = self.camera.take() {
            self.scene.camera = camera;
        } else {
            log::info!("{}: no camera; using the default", self.path.display());
        }
        self.scene.light_model.two_sided = self.materials.values().any(|(_, double)| *double);
        Ok(self.scene)
    }

    fn visit(&mut self, node: &gltf::Node, world: Mat4) -> Result<(), SceneError> {
        if node.skin().is_some() {
            log::warn!(
                "{}: nodes[{}]: skin ignored; the mesh is drawn in its bind pose",
                self.path.display(),
                node.index()
            );
        }
        if let Some(camera) = node.camera()
            && self.camera.is_none()
        {
            self.camera = Some(convert_camera(self.path, &camera, world, &mut self.scene)?);
        }
        if let Some(light) = node.light() {
            let converted = light::convert(self.path, &light, world, node.name())?;
            self.scene.lights.push(converted);
        }
        if let Some(mesh) = node.mesh() {
            if world.determinant().abs() < 1e-12 || !world.is_finite() {
                log::warn!(
                    "{}: nodes[{}]: singular transform; its mesh is skipped",
                    self.path.display(),
                    node.index()
                );
                return Ok(());
            }
            self.add_mesh(node, &mesh, world)?;
        }
        Ok(())
    }

    fn add_mesh(
        &mut self,
        node: &gltf::Node,
        mesh: &gltf::Mesh,
        world: Mat4,
    ) -> Result<(), SceneError> {
        let base_name = node
            .name()
            .or(mesh.name())
            .map(str::to_string)
            .unwrap_or_else(|| format!("node{}", node.index()));
        let count = mesh.primitives().len();
        for primitive in mesh.primitives() {
            let key = (mesh.index(), primitive.index());
            let material = self.material(&primitive.material())?;
            let opaque = primitive.material().alpha_mode() == gltf::material::AlphaMode::Opaque;
            let converted = match self.meshes.get(&key) {
                Some(m) => Some(m.clone()),
                None => {
                    let field = format!("meshes[{}].primitives[{}]", key.0, key.1);
                    let set = texture::uv_set(&primitive.material());
                    let m = mesh::convert(self.doc, self.path, &field, &primitive, set)?
                        .map(|m| Arc::new(tint_by_material(m, &material, opaque)));
                    if let Some(m) = &m {
                        self.meshes.insert(key, m.clone());
                    }
                    m
                }
            };
            let Some(converted) = converted else { continue };
            if converted.colors.is_some() {
                self.scene.settings.color_material = Some(ColorMaterial::default());
            }
            self.scene.objects.push(Object {
                name: if count > 1 {
                    format!("{base_name}#{}", primitive.index())
                } else {
                    base_name.clone()
                },
                mesh: converted,
                material,
                transform: world,
                shading: None,
            });
        }
        Ok(())
    }

    /// A primitive's material; glTF's default material (no `material`) becomes OpenGL's default.
    fn material(&mut self, material: &gltf::Material) -> Result<FacedMaterial, SceneError> {
        let Some(index) = material.index() else {
            return Ok(FacedMaterial::default());
        };
        if let Some((m, _)) = self.materials.get(&index) {
            return Ok(m.clone());
        }
        let (mut front, mut back) = material::convert(self.path, material)?;
        let field = format!("materials[{index}]");
        let textures =
            texture::material_textures(self.doc, self.path, &field, material, &mut self.images)?;
        front.textures = textures.clone();
        back.textures = textures;
        let faced = FacedMaterial { front, back };
        self.materials
            .insert(index, (faced.clone(), material.double_sided()));
        Ok(faced)
    }
}

/// glTF's `COLOR_0` multiplies the base colour; in the local reading the base colour becomes
/// ambient and diffuse alike (`pbr_to_phong`), so the vertex colours become `COLOR_0` times the
/// material's diffuse colour and alpha, which `glColorMaterial(GL_FRONT_AND_BACK,
/// GL_AMBIENT_AND_DIFFUSE)` then puts in place of both (docs/gltf-mapping.md). An `OPAQUE`
/// material ignores alpha, `COLOR_0`'s included.
fn tint_by_material(mut mesh: Mesh, material: &FacedMaterial, opaque: bool) -> Mesh {
    let m = &material.front;
    let tint = m.diffuse.extend(m.alpha);
    if let Some(colors) = mesh.colors.as_mut() {
        for c in colors {
            *c *= tint;
            if opaque {
                c.w = 1.0;
            }
        }
    }
    mesh
}

/// A node's local matrix, checked finite.
fn node_matrix(path: &Path, node: &gltf::Node) -> Result<Mat4, SceneError> {
    let m = Mat4::from_cols_array_2d(&node.transform().matrix());
    if !m.is_finite() {
        return Err(SceneError::invalid(
            path,
            format!("nodes[{}]", node.index()),
            "matrix or translation/rotation/scale is not finite",
        ));
    }
    Ok(m)
}

/// The camera at a node: eye at the node's origin looking down its −Z with +Y up.
///
/// A perspective camera becomes `Camera::LookAt` with the target one unit ahead; `yfov` in
/// degrees; no `zfar` (an infinite projection) becomes `far = 10⁴·znear`; `aspectRatio`, when
/// given, sets the image height to `width / aspectRatio`. An orthographic camera becomes
/// `Camera::Matrices` with glTF's orthographic projection.
fn convert_camera(
    path: &Path,
    camera: &gltf::Camera,
    world: Mat4,
    scene: &mut Scene,
) -> Result<Camera, SceneError> {
    let field = format!("cameras[{}]", camera.index());
    let bad =
        |what: &str, message: String| SceneError::invalid(path, format!("{field}.{what}"), message);
    let eye = world.transform_point3(Vec3::ZERO);
    let forward = world.transform_vector3(Vec3::NEG_Z).normalize_or_zero();
    let up = world.transform_vector3(Vec3::Y).normalize_or_zero();
    if !eye.is_finite()
        || forward == Vec3::ZERO
        || up == Vec3::ZERO
        || forward.cross(up) == Vec3::ZERO
    {
        return Err(bad("node", "its node's transform is degenerate".into()));
    }
    match camera.projection() {
        gltf::camera::Projection::Perspective(p) => {
            let (yfov, near) = (p.yfov(), p.znear());
            if !(yfov > 0.0 && yfov < std::f32::consts::PI) {
                return Err(bad("perspective.yfov", format!("{yfov} must be in (0, π)")));
            }
            if !(near > 0.0 && near.is_finite()) {
                return Err(bad("perspective.znear", format!("{near} must be > 0")));
            }
            let far = p.zfar().unwrap_or(near * 1e4);
            if !(far > near && far.is_finite()) {
                return Err(bad("perspective.zfar", format!("{far} must exceed znear")));
            }
            if let Some(aspect) = p.aspect_ratio() {
                if !(aspect > 0.0 && aspect.is_finite()) {
                    return Err(bad(
                        "perspective.aspectRatio",
                        format!("{aspect} must be > 0"),
                    ));
                }
                let height = (scene.settings.width as f32 / aspect).round();
                scene.settings.height = height.clamp(1.0, 65536.0) as u32;
            }
            Ok(Camera::LookAt {
                eye,
                target: eye + forward,
                up,
                fovy_deg: yfov.to_degrees(),
                near,
                far,
            })
        }
        gltf::camera::Projection::Orthographic(o) => {
            let (xmag, ymag, near, far) = (o.xmag(), o.ymag(), o.znear(), o.zfar());
            let ok = [xmag, ymag, near, far].iter().all(|v| v.is_finite())
                && xmag != 0.0
                && ymag != 0.0
                && near >= 0.0
                && far > near;
            if !ok {
                return Err(bad(
                    "orthographic",
                    format!("xmag {xmag}, ymag {ymag}, znear {near}, zfar {far} are not usable"),
                ));
            }
            // glTF 2.0 §3.10.3: the orthographic projection, NDC z in [−1, 1].
            #[rustfmt::skip]
            let projection = Mat4::from_cols_array(&[
                1.0 / xmag, 0.0, 0.0, 0.0,
                0.0, 1.0 / ymag, 0.0, 0.0,
                0.0, 0.0, 2.0 / (near - far), 0.0,
                0.0, 0.0, (far + near) / (near - far), 1.0,
            ]);
            let view = glam::camera::rh::view::look_at_mat4(eye, eye + forward, up);
            Ok(Camera::Matrices { view, projection })
        }
    }
}
