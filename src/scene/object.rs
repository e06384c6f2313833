//! Objects: a mesh placed in the world with its materials and an optional shading override.

use std::sync::Arc;

use glam::{Mat3, Mat4};
use serde::{Deserialize, Serialize};

use super::material::FacedMaterial;
use super::mesh::Mesh;

/// How colour varies across a triangle in the local model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Shading {
    /// One colour per triangle (`glShadeModel(GL_FLAT)`); see [`FlatSource`].
    Flat,
    /// Lighting per vertex, colours interpolated (`GL_SMOOTH`): what OpenGL does.
    #[default]
    Gouraud,
    /// Normals interpolated, lighting per pixel.
    Phong,
}

/// Where a flat-shaded triangle takes its one colour from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FlatSource {
    /// The colour lit at the triangle's last vertex (OpenGL's default provoking vertex).
    #[default]
    LastVertex,
    /// The colour lit at the first vertex (`GL_FIRST_VERTEX_CONVENTION`).
    FirstVertex,
    /// Lit once at the centroid with the geometric face normal.
    FaceNormal,
}

/// One instance of a mesh in the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Object {
    pub name: String,
    /// Shared so that many objects can draw one mesh without copies.
    pub mesh: Arc<Mesh>,
    pub material: FacedMaterial,
    /// Model → world.
    pub transform: Mat4,
    /// Overrides the scene's default shading for this object.
    pub shading: Option<Shading>,
}

impl Object {
    /// Transforms normals model → world (inverse transpose of the upper 3x3).
    pub fn normal_matrix(&self) -> Mat3 {
        Mat3::from_mat4(self.transform).inverse().transpose()
    }
}
