//! Texture coordinates in the path tracer: each triangle's three corners in BVH order, for the
//! look-ups that need a hit's `(s, t)` (cut-outs, emission textures). Built only for scenes
//! that use them.

use glam::Vec2;

use crate::scene::{Mesh, Scene};

/// The texture coordinates of the corners `idx` of `mesh` (zero where it has none).
pub fn corner_uvs(mesh: &Mesh, idx: [u32; 3]) -> [Vec2; 3] {
    idx.map(|i| {
        mesh.uvs
            .as_ref()
            .and_then(|u| u.get(i as usize).copied())
            .unwrap_or_default()
    })
}

/// Per triangle in BVH order: its corners' texture coordinates.
#[derive(Debug, Clone)]
pub struct TriangleUvs {
    corners: Vec<[Vec2; 3]>,
}

impl TriangleUvs {
    /// `order` maps BVH order to the triangles in scene order (objects' triangles one after
    /// another).
    pub fn new(scene: &Scene, order: &[u32]) -> Self {
        let scene_order: Vec<[Vec2; 3]> = scene
            .objects
            .iter()
            .flat_map(|o| o.mesh.indices.iter().map(|&idx| corner_uvs(&o.mesh, idx)))
            .collect();
        Self {
            corners: order.iter().map(|&i| scene_order[i as usize]).collect(),
        }
    }

    /// The coordinates at barycentrics `b` of triangle `prim` (BVH order).
    #[inline]
    pub fn at(&self, prim: u32, b: [f32; 3]) -> Vec2 {
        let st = &self.corners[prim as usize];
        st[0] * b[0] + st[1] * b[1] + st[2] * b[2]
    }
}
