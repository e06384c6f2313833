//! Triangle meshes: indexed positions with per-vertex normals and optional UVs.

use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};

/// An indexed triangle mesh. Triangles wind counter-clockwise seen from their front.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Mesh {
    pub positions: Vec<Vec3>,
    /// One unit normal per position (see [`Mesh::generate_normals`] when a file has none).
    pub normals: Vec<Vec3>,
    pub uvs: Option<Vec<Vec2>>,
    pub indices: Vec<[u32; 3]>,
}

impl Mesh {
    pub fn triangle_count(&self) -> usize {
        self.indices.len()
    }

    /// The three corner positions of triangle `t`.
    pub fn triangle(&self, t: usize) -> [Vec3; 3] {
        let [a, b, c] = self.indices[t];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }

    /// Unnormalised face normal (twice the area, pointing to the front).
    pub fn face_normal(&self, t: usize) -> Vec3 {
        let [a, b, c] = self.triangle(t);
        (b - a).cross(c - a)
    }

    /// Replaces `normals` with area-weighted vertex normals. Faces meeting at a vertex at more
    /// than `crease_deg` from the vertex's average are split off onto a copy of that vertex, so
    /// hard edges stay hard; `crease_deg >= 180` smooths everything, `0` makes every face flat.
    pub fn generate_normals(&mut self, crease_deg: f32) {
        let face: Vec<Vec3> = (0..self.indices.len())
            .map(|t| self.face_normal(t))
            .collect();
        let mut smooth = vec![Vec3::ZERO; self.positions.len()];
        for (t, tri) in self.indices.iter().enumerate() {
            for &v in tri {
                smooth[v as usize] += face[t];
            }
        }
        let smooth: Vec<Vec3> = smooth.into_iter().map(|n| n.normalize_or_zero()).collect();
        if crease_deg >= 180.0 {
            self.normals = smooth;
            return;
        }
        // Split vertices whose faces deviate from the average by more than the crease angle:
        // each such corner gets its own vertex carrying that face's normal group.
        let cos_crease = crease_deg.to_radians().cos();
        let mut positions = self.positions.clone();
        let mut uvs = self.uvs.clone();
        let mut normals = vec![Vec3::ZERO; positions.len()];
        let mut sums = vec![Vec3::ZERO; positions.len()];
        // First pass: corners within the crease of their vertex average accumulate onto it.
        let mut corner_vertex = vec![[0u32; 3]; self.indices.len()];
        for (t, tri) in self.indices.iter().enumerate() {
            let fnrm = face[t].normalize_or_zero();
            for (k, &v) in tri.iter().enumerate() {
                if fnrm.dot(smooth[v as usize]) >= cos_crease {
                    sums[v as usize] += face[t];
                    corner_vertex[t][k] = v;
                } else {
                    let nv = positions.len() as u32;
                    positions.push(self.positions[v as usize]);
                    if let Some(uv) = uvs.as_mut() {
                        let value = uv[v as usize];
                        uv.push(value);
                    }
                    normals.push(fnrm);
                    sums.push(face[t]);
                    corner_vertex[t][k] = nv;
                }
            }
        }
        for (n, s) in normals.iter_mut().zip(&sums) {
            *n = s.normalize_or_zero();
        }
        self.positions = positions;
        self.uvs = uvs;
        self.normals = normals;
        self.indices = corner_vertex;
    }

    /// Axis-aligned bounds `(min, max)`; `None` for an empty mesh.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let first = *self.positions.first()?;
        Some(
            self.positions
                .iter()
                .fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p))),
        )
    }
}
