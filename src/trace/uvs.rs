//! Texture coordinates in the path tracer: each triangle's three corners in BVH order, for the
//! look-ups that need a hit's `(s, t)` (diffuse, emission and opacity textures), and the ray
//! cone's level of detail there (Akenine-Möller et al., "Texture Level of Detail Strategies for
//! Real-Time Ray Tracing", Ray Tracing Gems 2019, ch. 20): a cone `width` wide at the hit, along
//! `dir`, covers `λ = ½·log2(uv area / world area) + log2(width / |n_g·dir|)` of the texture
//! (in units of the whole texture; each look-up adds log2 of its texture's size). The normal is
//! the triangle's own: the texture lies on the flat triangle, as OpenGL's screen-space
//! derivatives see it. Built only for scenes that use them.

use glam::{Vec2, Vec3};

use super::geometry::Triangle;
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

/// A ray cone where it meets a surface: its width there and the ray's unit direction.
#[derive(Debug, Clone, Copy)]
pub struct Cone {
    pub width: f32,
    pub dir: Vec3,
}

/// Per triangle in BVH order: its corners' texture coordinates and the part of the level of
/// detail that depends on the triangle alone.
#[derive(Debug, Clone)]
pub struct TriangleUvs {
    corners: Vec<[Vec2; 3]>,
    /// `½·log2(uv area / world area)` (0 for a triangle with no area in either).
    density: Vec<f32>,
}

impl TriangleUvs {
    /// `order` maps BVH order to the triangles in scene order (objects' triangles one after
    /// another); `tris` are the tracer's triangles in BVH order.
    pub fn new(scene: &Scene, order: &[u32], tris: &[Triangle]) -> Self {
        let scene_order: Vec<[Vec2; 3]> = scene
            .objects
            .iter()
            .flat_map(|o| o.mesh.indices.iter().map(|&idx| corner_uvs(&o.mesh, idx)))
            .collect();
        let corners: Vec<[Vec2; 3]> = order.iter().map(|&i| scene_order[i as usize]).collect();
        let density = corners
            .iter()
            .zip(tris)
            .map(|(st, tri)| {
                let uv = 0.5 * (st[1] - st[0]).perp_dot(st[2] - st[0]).abs();
                if tri.area > 0.0 && uv > 0.0 {
                    0.5 * (uv / tri.area).log2()
                } else {
                    0.0
                }
            })
            .collect();
        Self { corners, density }
    }

    /// The coordinates at barycentrics `b` of triangle `prim` (BVH order).
    #[inline]
    pub fn at(&self, prim: u32, b: [f32; 3]) -> Vec2 {
        let st = &self.corners[prim as usize];
        st[0] * b[0] + st[1] * b[1] + st[2] * b[2]
    }

    /// The level of detail of `cone` on triangle `prim`, whose unit geometric normal is `ng`.
    #[inline]
    pub fn lod(&self, prim: u32, cone: Cone, ng: Vec3) -> f32 {
        let cos = ng.dot(cone.dir).abs().max(1e-6);
        self.density[prim as usize] + (cone.width / cos).max(f32::MIN_POSITIVE).log2()
    }
}
