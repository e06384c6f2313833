//! Wavefront OBJ/MTL through tobj: triangulated, single-indexed meshes with their MTL materials.
//!
//! MTL is the Phong model and maps one to one: `Ka` → ambient, `Kd` → diffuse, `Ks` → specular,
//! `Ns` → shininess, `Ke` → emission, `d` → alpha (or `1 − Tr`). A statement the MTL leaves out
//! keeps OpenGL's default ([`Material::default`]). Shapes without normals get smooth normals
//! split at a crease angle ([`Mesh::generate_normals`]).

use std::io::BufReader;
use std::path::Path;

use glam::{Vec2, Vec3};

use super::{Material, Mesh, SceneError};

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
    let bytes = std::fs::read(path).map_err(|source| SceneError::Io {
        path: path.to_path_buf(),
        source,
    })?;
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
    let (models, materials) =
        tobj::load_obj_buf(&mut BufReader::new(bytes), &load_options, |mtl: &Path| {
            if options.use_mtl {
                let file = std::fs::File::open(dir.join(mtl))
                    .map_err(|_| tobj::LoadError::OpenFileFailed)?;
                tobj::load_mtl_buf(&mut BufReader::new(file))
            } else {
                Ok(Default::default())
            }
        })
        .map_err(|e| obj_error(format!("{e}")))?;
    let materials = if options.use_mtl {
        materials.map_err(|e| obj_error(format!("cannot read its MTL file: {e}")))?
    } else {
        Vec::new()
    };
    models
        .into_iter()
        .enumerate()
        .map(|(i, model)| {
            let material = match model.mesh.material_id {
                Some(id) if options.use_mtl => {
                    Some(materials.get(id).map(material_from_mtl).ok_or_else(|| {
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

/// Maps one MTL material to the Phong material, statement by statement.
pub fn material_from_mtl(m: &tobj::Material) -> Material {
    let d = Material::default();
    let rgb = |v: Option<[f32; 3]>, default: Vec3| v.map(Vec3::from_array).unwrap_or(default);
    // tobj parses `Ke` itself; older writers' spellings land in `unknown_param`.
    let emission = m.emissive.or_else(|| {
        let text = m.unknown_param.get("Ke")?;
        let v: Vec<f32> = text
            .split_whitespace()
            .filter_map(|s| s.parse().ok())
            .collect();
        (v.len() == 3).then(|| [v[0], v[1], v[2]])
    });
    Material {
        ambient: rgb(m.ambient, d.ambient),
        diffuse: rgb(m.diffuse, d.diffuse),
        specular: rgb(m.specular, d.specular),
        emission: rgb(emission, d.emission),
        shininess: m.shininess.unwrap_or(d.shininess),
        // `Tr` is the transparency some exporters write instead of `d`: alpha = 1 − Tr.
        alpha: m
            .dissolve
            .or_else(|| {
                let tr: f32 = m.unknown_param.get("Tr")?.trim().parse().ok()?;
                Some(1.0 - tr)
            })
            .unwrap_or(d.alpha),
    }
}

fn mesh_from_tobj(m: &tobj::Mesh, crease_deg: f32) -> Result<Mesh, String> {
    let vec3s = |v: &[f32]| -> Vec<Vec3> { v.chunks_exact(3).map(Vec3::from_slice).collect() };
    let positions = vec3s(&m.positions);
    let count = positions.len();
    let normals = vec3s(&m.normals);
    let uvs: Vec<Vec2> = m.texcoords.chunks_exact(2).map(Vec2::from_slice).collect();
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
    let mut mesh = Mesh {
        positions,
        normals: Vec::new(),
        uvs: (uvs.len() == count && count > 0).then_some(uvs),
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
