//! glTF primitives → [`Mesh`]: triangles (lists, strips and fans), positions, normals, UVs (the
//! one `TEXCOORD_n` set that the primitive's material reads) and `COLOR_0` vertex colours.

use std::path::Path;

use glam::{Vec2, Vec3, Vec4};
use gltf::Semantic;
use gltf::accessor::Dimensions;
use gltf::mesh::Mode;

use super::super::{Mesh, SceneError};
use super::data::{Document, Want, read_accessor};

/// Converts one primitive, its UVs from `TEXCOORD_{uv_set}`; `Ok(None)` for primitives we skip
/// (points and lines).
pub(super) fn convert(
    doc: &Document,
    path: &Path,
    field: &str,
    primitive: &gltf::Primitive,
    uv_set: u32,
) -> Result<Option<Mesh>, SceneError> {
    let mode = primitive.mode();
    if !matches!(
        mode,
        Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
    ) {
        log::warn!(
            "{}: {field}: {mode:?} primitive skipped (only triangles are drawn)",
            path.display()
        );
        return Ok(None);
    }
    if primitive.morph_targets().len() > 0 {
        log::warn!("{}: {field}: morph targets ignored", path.display());
    }
    let mut positions_accessor = None;
    let mut normals_accessor = None;
    let mut uv_accessor = None;
    let mut color_accessor = None;
    for (semantic, accessor) in primitive.attributes() {
        match semantic {
            Semantic::Positions => positions_accessor = Some(accessor),
            Semantic::Normals => normals_accessor = Some(accessor),
            Semantic::TexCoords(set) if set == uv_set => uv_accessor = Some(accessor),
            Semantic::Colors(0) => color_accessor = Some(accessor),
            Semantic::Colors(set) => {
                log::warn!(
                    "{}: {field}: COLOR_{set} ignored (only COLOR_0 is drawn)",
                    path.display()
                )
            }
            _ => {}
        }
    }
    let attr = |name: &str| format!("{field}.attributes.{name}");
    let positions_accessor =
        positions_accessor.ok_or_else(|| SceneError::invalid(path, attr("POSITION"), "missing"))?;
    let positions = vectors3(
        read_accessor(
            doc,
            path,
            &attr("POSITION"),
            &positions_accessor,
            Dimensions::Vec3,
            Want::Float,
        )?,
        path,
        &attr("POSITION"),
    )?;
    if positions.is_empty() {
        return Err(SceneError::invalid(
            path,
            attr("POSITION"),
            "has no vertices",
        ));
    }
    let n = positions.len();
    let same_count = |name: &str, len: usize| {
        if len == n {
            Ok(())
        } else {
            Err(SceneError::invalid(
                path,
                attr(name),
                format!("has {len} elements but POSITION has {n}"),
            ))
        }
    };
    let normals = match normals_accessor {
        Some(a) => {
            let raw = read_accessor(
                doc,
                path,
                &attr("NORMAL"),
                &a,
                Dimensions::Vec3,
                Want::Float,
            )?;
            let normals = vectors3(raw, path, &attr("NORMAL"))?;
            same_count("NORMAL", normals.len())?;
            let mut unit = Vec::with_capacity(n);
            for (i, v) in normals.into_iter().enumerate() {
                let len = v.length();
                if len < 1e-12 {
                    return Err(SceneError::invalid(
                        path,
                        attr("NORMAL"),
                        format!("normal {i} has zero length"),
                    ));
                }
                unit.push(v / len);
            }
            Some(unit)
        }
        None => None,
    };
    let texcoord = format!("TEXCOORD_{uv_set}");
    let uvs = match uv_accessor {
        Some(a) => {
            let raw = read_accessor(
                doc,
                path,
                &attr(&texcoord),
                &a,
                Dimensions::Vec2,
                Want::FloatOrUnorm,
            )?;
            if raw.iter().any(|v| !v.is_finite()) {
                return Err(SceneError::invalid(
                    path,
                    attr(&texcoord),
                    "non-finite value",
                ));
            }
            let uvs: Vec<Vec2> = raw
                .chunks_exact(2)
                .map(|c| Vec2::new(c[0] as f32, c[1] as f32))
                .collect();
            same_count(&texcoord, uvs.len())?;
            Some(uvs)
        }
        None => None,
    };
    let colors = match color_accessor {
        Some(a) => {
            let colors = read_colors(doc, path, &attr("COLOR_0"), &a)?;
            same_count("COLOR_0", colors.len())?;
            Some(colors)
        }
        None => None,
    };
    let order: Vec<u32> = match primitive.indices() {
        Some(a) => {
            let name = format!("{field}.indices");
            let raw = read_accessor(doc, path, &name, &a, Dimensions::Scalar, Want::Index)?;
            let mut indices = Vec::with_capacity(raw.len());
            for (k, i) in raw.into_iter().enumerate() {
                if i as usize >= n {
                    return Err(SceneError::invalid(
                        path,
                        &name,
                        format!("index {k} is {i}, but there are only {n} vertices"),
                    ));
                }
                indices.push(i as u32);
            }
            indices
        }
        None => (0..n as u32).collect(),
    };
    let indices = triangles(mode, &order);
    if mode == Mode::Triangles && !order.len().is_multiple_of(3) {
        return Err(SceneError::invalid(
            path,
            format!("{field}.indices"),
            format!("{} indices is not a multiple of 3", order.len()),
        ));
    }
    if indices.is_empty() {
        return Err(SceneError::invalid(path, field, "has no triangles"));
    }
    let mut mesh = Mesh {
        positions,
        normals: normals.clone().unwrap_or_default(),
        uvs,
        colors,
        indices,
    };
    if normals.is_none() {
        // glTF 2.0 §3.7.2.1: without normals, clients must compute flat normals.
        mesh.generate_normals(0.0);
    }
    Ok(Some(mesh))
}

/// `COLOR_0`: VEC3 or VEC4 of `FLOAT` or normalised `UNSIGNED_BYTE` / `UNSIGNED_SHORT`, linear
/// (glTF 2.0 §3.7.2.1); VEC3 has alpha 1.
fn read_colors(
    doc: &Document,
    path: &Path,
    field: &str,
    accessor: &gltf::Accessor,
) -> Result<Vec<Vec4>, SceneError> {
    let dims = match accessor.dimensions() {
        Dimensions::Vec4 => Dimensions::Vec4,
        _ => Dimensions::Vec3,
    };
    let raw = read_accessor(doc, path, field, accessor, dims, Want::FloatOrUnorm)?;
    if let Some(k) = raw.iter().position(|v| !v.is_finite()) {
        return Err(SceneError::invalid(
            path,
            field,
            format!("element {} is not finite", k / dims.multiplicity()),
        ));
    }
    Ok(raw
        .chunks_exact(dims.multiplicity())
        .map(|c| {
            let alpha = c.get(3).copied().unwrap_or(1.0);
            Vec4::new(c[0] as f32, c[1] as f32, c[2] as f32, alpha as f32)
        })
        .collect())
}

/// Flattened `f64` triples → `Vec3`, rejecting non-finite values.
fn vectors3(raw: Vec<f64>, path: &Path, field: &str) -> Result<Vec<Vec3>, SceneError> {
    if let Some(k) = raw.iter().position(|v| !v.is_finite()) {
        return Err(SceneError::invalid(
            path,
            field,
            format!("element {} is not finite", k / 3),
        ));
    }
    Ok(raw
        .chunks_exact(3)
        .map(|c| Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32))
        .collect())
}

/// Triangles of a list, strip or fan (glTF 2.0 §3.7.2.1 gives the vertex orders).
fn triangles(mode: Mode, order: &[u32]) -> Vec<[u32; 3]> {
    match mode {
        Mode::TriangleStrip => (2..order.len())
            .map(|i| {
                if i % 2 == 0 {
                    [order[i - 2], order[i - 1], order[i]]
                } else {
                    [order[i - 1], order[i - 2], order[i]]
                }
            })
            .collect(),
        Mode::TriangleFan => (2..order.len())
            .map(|i| [order[i - 1], order[i], order[0]])
            .collect(),
        _ => order.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
    }
}
