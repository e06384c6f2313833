//! The camera: `gluLookAt` + `gluPerspective`, or the two matrices read back from an OpenGL
//! program, so that a scene exported from one reproduces exactly.
//!
//! Conventions are OpenGL's: eye space is right-handed and looks down `-z`; the projection maps
//! eye space to clip space with NDC `z` in `[-1, 1]`. Both renderers use [`Camera::view`] and
//! [`Camera::projection`], so their pixels see the same rays.

use glam::{Mat4, Vec3};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Camera {
    /// A pinhole camera placed like `gluLookAt(eye, target, up)` with `gluPerspective(fovy, aspect,
    /// near, far)`; the aspect ratio comes from the image size.
    LookAt {
        eye: Vec3,
        target: Vec3,
        up: Vec3,
        fovy_deg: f32,
        near: f32,
        far: f32,
    },
    /// Explicit world → eye and eye → clip matrices (column-major, as `glGetFloatv` returns them).
    Matrices { view: Mat4, projection: Mat4 },
}

impl Default for Camera {
    fn default() -> Self {
        Camera::LookAt {
            eye: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fovy_deg: 45.0,
            near: 0.1,
            far: 100.0,
        }
    }
}

impl Camera {
    /// World → eye.
    pub fn view(&self) -> Mat4 {
        match *self {
            Camera::LookAt {
                eye, target, up, ..
            } => glam::camera::rh::view::look_at_mat4(eye, target, up),
            Camera::Matrices { view, .. } => view,
        }
    }

    /// Eye → clip for an image of the given aspect ratio (width / height). Explicit matrices are
    /// returned unchanged: they already fix their aspect.
    pub fn projection(&self, aspect: f32) -> Mat4 {
        match *self {
            Camera::LookAt {
                fovy_deg,
                near,
                far,
                ..
            } => glam::camera::rh::proj::opengl::perspective(
                fovy_deg.to_radians(),
                aspect,
                near,
                far,
            ),
            Camera::Matrices { projection, .. } => projection,
        }
    }

    /// The eye position in world space.
    pub fn eye(&self) -> Vec3 {
        match *self {
            Camera::LookAt { eye, .. } => eye,
            Camera::Matrices { view, .. } => view.inverse().transform_point3(Vec3::ZERO),
        }
    }
}
