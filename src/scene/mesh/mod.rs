//! Triangle meshes: indexed positions with per-vertex normals and optional UVs and colours.

mod normals;

use glam::{Vec2, Vec3, Vec4};
use serde::{Deserialize, Serialize};

/// An indexed triangle mesh. Triangles wind counter-clockwise seen from their front.
/// `{:?}` prints the counts, not the vertices.
#[derive(Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Mesh {
    pub positions: Vec<Vec3>,
    /// One unit normal per position (see [`Mesh::generate_normals`] when a file has none).
    pub normals: Vec<Vec3>,
    /// Texture coordinates `(s, t)`, one per position: t = 0 is the texture image's first
    /// (top) row, as in glTF and Vulkan (OBJ's `vt`, whose v = 0 is the bottom row, is flipped
    /// on load).
    pub uvs: Option<Vec<Vec2>>,
    /// Linear RGBA vertex colours, one per position (glTF's `COLOR_0`, OBJ's `v x y z r g b`):
    /// OpenGL's current colour per vertex, read through [`super::ColorMaterial`]. `None`: no
    /// per-vertex colour, and no renderer pays for one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub colors: Option<Vec<Vec4>>,
    pub indices: Vec<[u32; 3]>,
}

impl std::fmt::Debug for Mesh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Mesh")
            .field("positions", &self.positions.len())
            .field("triangles", &self.indices.len())
            .field("uvs", &self.uvs.is_some())
            .finish_non_exhaustive()
    }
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

    /// Replaces `normals` with generated ones, smooth across an edge where the two faces'
    /// normals are at most `crease_deg` apart and hard elsewhere, as Blender's auto smooth: the
    /// faces around a position are grouped into fans joined by smooth edges, and each fan gets
    /// its own vertex (a copy where needed) with the angle-weighted average of its faces'
    /// normals. `0` makes every face flat, `180` smooths every edge.
    ///
    /// Vertices at the same position are one vertex here (a UV seam does not crease). Faces of
    /// zero area draw nothing and take no part; a vertex that only they use gets +z.
    pub fn generate_normals(&mut self, crease_deg: f32) {
        let normals = normals::generate(self, crease_deg);
        self.positions = normals.positions;
        self.uvs = normals.uvs;
        self.colors = normals.colors;
        self.normals = normals.normals;
        self.indices = normals.indices;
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
