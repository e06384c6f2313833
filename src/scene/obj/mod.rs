//! Wavefront OBJ through tobj (triangulated, single-indexed meshes) with their MTL materials,
//! read by [`parse_mtl`].
//!
//! MTL is the Phong model and maps one to one: `Ka` → ambient, `Kd` → diffuse, `Ks` → specular,
//! `Ns` → shininess, `Ke` → emission, `d` → alpha (or `1 − Tr`). A statement the MTL leaves out
//! keeps OpenGL's default ([`Material::default`]). Shapes without normals get smooth normals
//! split at a crease angle ([`Mesh::generate_normals`]).

mod mtl;
mod mtl_maps;

use std::cell::RefCell;
use std::io::BufReader;
use std::path::Path;

use glam::{Vec2, Vec3, Vec4};

use super::file::input::{Input, read_input};
use super::{Material, Mesh, SceneError};
pub use mtl::parse_mtl;

/// Generated normals stay smooth across edges up to this angle (degrees).
pub const DEFAULT_CREASE_DEG: f32 = 60.0;

/// One `o`/`g` group of an OBJ file.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjShape {
    pub name: String,
    pub mesh: Mesh,
    /// The shape's `usemtl` material from the MTL file, if it has one.
    pub material: Option<Material>,
}

/// How to read an OBJ file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjOptions {
    /// Read the `mtllib` files; when false, shapes carry no material.
    pub use_mtl: bool,
    /// Crease angle in degrees for normals the file does not give.
    pub crease_deg: f32,
}

impl Default for ObjOptions {
    fn default() -> Self {
        Self {
            use_mtl: true,
            crease_deg: DEFAULT_CREASE_DEG,
        }
    }
}

/// Loads an OBJ file and its MTL files (resolved against the OBJ's folder).
pub fn load_obj(path: &Path) -> Result<Vec<ObjShape>, SceneError> {
    load_obj_with(path, ObjOptions::default())
}

/// [`load_obj`] with options.
pub fn load_obj_with(path: &Path, options: ObjOptions) -> Result<Vec<ObjShape>, SceneError> {
    let bytes = read_input(path, Input::Obj)?;
    parse_obj(&bytes, path, options)
}

/// Parses OBJ text already in memory; `path` names it in errors and locates its MTL files.
pub fn parse_obj(
    bytes: &[u8],
    path: &Path,
    options: ObjOptions,
) -> Result<Vec<ObjShape>, SceneError> {
    let obj_error = |message: String| SceneError::Obj {
        path: path.to_path_buf(),
        message,
    };
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let load_options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
    };
    // tobj only hands the OBJ's `mtllib` names to this loader; the MTL text is read by
    // [`parse_mtl`]. tobj gets the names (for `usemtl`) and we keep the materials, in the same
    // order as tobj appends them; the first MTL error is kept here, since tobj's own error
    // type cannot carry it (and tobj drops it when another MTL file loaded).
    let materials: RefCell<Vec<Material>> = RefCell::new(Vec::new());
    let mtl_error: RefCell<Option<SceneError>> = RefCell::new(None);
    let loaded = tobj::load_obj_buf(&mut BufReader::new(bytes), &load_options, |mtl: &Path| {
        if !options.use_mtl || mtl_error.borrow().is_some() {
            return Err(tobj::LoadError::OpenFileFailed);
        }
        let mtl_path = dir.join(mtl);
        let parsed = read_input(&mtl_path, Input::Mtl)
            .map_err(|e| obj_error(format!("cannot read its MTL file: {e}")))
            .and_then(|text| parse_mtl(&text, &mtl_path));
        match parsed {
            Ok(list) => {
                let mut names = Vec::with_capacity(list.len());
                for (name, material) in list {
                    names.push(tobj::Material {
                        name,
                        ..Default::default()
                    });
                    materials.borrow_mut().push(material);
                }
                // A name defined twice means its last definition, as in tobj.
                let map = names
                    .iter()
                    .enumerate()
                    .map(|(i, m)| (m.name.clone(), i))
                    .collect();
                Ok((names, map))
            }
            Err(e) => {
                *mtl_error.borrow_mut() = Some(e);
                Err(tobj::LoadError::MaterialParseError)
            }
        }
    });
    if let Some(e) = mtl_error.into_inner() {
        return Err(e);
    }
    let (models, _) = loaded.map_err(|e| obj_error(format!("{e}")))?;
    let materials = materials.into_inner();
    models
        .into_iter()
        .enumerate()
        .map(|(i, model)| {
            let material = match model.mesh.material_id {
                Some(id) if options.use_mtl => {
                    Some(materials.get(id).cloned().ok_or_else(|| {
                        obj_error(format!("shape {i} uses a missing material {id}"))
                    })?)
                }
                _ => None,
            };
            let name = if model.name.is_empty() || model.name == "unnamed_object" {
                format!("shape{i}")
            } else {
                model.name.clone()
            };
            let mesh = mesh_from_tobj(&model.mesh, options.crease_deg)
                .map_err(|m| obj_error(format!("shape `{name}`: {m}")))?;
            Ok(ObjShape {
                name,
                mesh,
                material,
            })
        })
        .collect()
}

fn mesh_from_tobj(m: &tobj::Mesh, crease_deg: f32) -> Result<Mesh, String> {
    let vec3s = |v: &[f32]| -> Vec<Vec3> { v.chunks_exact(3).map(Vec3::from_slice).collect() };
    let positions = vec3s(&m.positions);
    let count = positions.len();
    let normals = vec3s(&m.normals);
    // OBJ's `vt` has v = 0 at the image's bottom; `Mesh::uvs` has t = 0 at its first (top) row.
    let uvs: Vec<Vec2> = m
        .texcoords
        .chunks_exact(2)
        .map(|c| Vec2::new(c[0], 1.0 - c[1]))
        .collect();
    if !m.indices.len().is_multiple_of(3) {
        return Err(format!("{} indices do not make triangles", m.indices.len()));
    }
    let indices: Vec<[u32; 3]> = m
        .indices
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .collect();
    if let Some(bad) = m.indices.iter().find(|&&i| i as usize >= count) {
        return Err(format!(
            "vertex index {bad} out of range ({count} vertices)"
        ));
    }
    // `v x y z r g b` (tobj reads the colours, in single-index mode one per position): taken
    // as linear, alpha 1.
    let colors: Vec<Vec4> = m
        .vertex_color
        .chunks_exact(3)
        .map(|c| Vec4::new(c[0], c[1], c[2], 1.0))
        .collect();
    let mut mesh = Mesh {
        positions,
        normals: Vec::new(),
        uvs: (uvs.len() == count && count > 0).then_some(uvs),
        colors: (colors.len() == count && count > 0).then_some(colors),
        indices,
    };
    // Single-index mode gives one normal per position when every face has them.
    if normals.len() == count && count > 0 {
        // OBJ does not promise unit normals; zero ones are left for validation to report.
        mesh.normals = normals.into_iter().map(|n| n.normalize_or_zero()).collect();
    } else {
        mesh.generate_normals(crease_deg);
    }
    Ok(mesh)
}
