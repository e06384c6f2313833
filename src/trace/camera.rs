//! The pinhole camera of the raster path: rays through the inverse of exactly
//! `projection(aspect) · view`, so both renderers see the same pixel centres. Pixel `(x, y)`
//! covers `[x, x+1) × [y, y+1)` with row 0 at the top (NDC `y = +1`); each sample is uniform in
//! its pixel (a box filter). Rays start on the near plane, as the raster clips there.
//!
//! A ray is found in eye space and then moved to the world, in `f64`: the two inverses kept
//! apart, so that a near plane at 1e-30 of the eye's distance from the origin is not lost in
//! the eye's translation (see [`Camera::ray`]).

use glam::{DMat4, DVec3, DVec4, Vec3};

use crate::scene::Scene;

pub struct Camera {
    inv_proj: DMat4,
    /// Eye → world; its upper 3x3 moves directions when the view is affine.
    inv_view: DMat4,
    /// `inverse(projection · view)`, for a view with a projective part (never from `gluLookAt`).
    inv_view_proj: Option<DMat4>,
    width: f64,
    height: f64,
}

impl Camera {
    pub fn new(scene: &Scene) -> Self {
        let s = &scene.settings;
        let view = scene.camera.view().as_dmat4();
        let proj = scene.camera.projection(s.aspect()).as_dmat4();
        let affine = view.row(3) == DVec4::W;
        Self {
            inv_proj: proj.inverse(),
            inv_view: view.inverse(),
            inv_view_proj: (!affine).then(|| (proj * view).inverse()),
            width: s.width as f64,
            height: s.height as f64,
        }
    }

    /// The ray through film position `(x + u₀, y + u₁)` in pixels: origin and unit direction.
    pub fn ray(&self, x: u32, y: u32, u: [f32; 2]) -> (Vec3, Vec3) {
        let nx = 2.0 * (x as f64 + u[0] as f64) / self.width - 1.0;
        let ny = 1.0 - 2.0 * (y as f64 + u[1] as f64) / self.height;
        let inv = self.inv_view_proj.unwrap_or(self.inv_proj);
        // The pixel's points are `(a + z·b).xyz / (a + z·b).w` for NDC depth `z`; their
        // derivative along `z` is `(b.xyz·a.w − a.xyz·b.w) / w²`, so that is the direction,
        // without the difference of two points (lost in rounding when the near plane is
        // closer to the eye than about 1e-16 of the eye's distance from the origin).
        let a = inv * DVec4::new(nx, ny, 0.0, 1.0);
        let b = inv * DVec4::new(0.0, 0.0, 1.0, 0.0);
        let near = a - b;
        let origin = near.truncate() / near.w;
        let d = b.truncate() * a.w - a.truncate() * b.w;
        let (origin, d): (DVec3, DVec3) = match self.inv_view_proj {
            Some(_) => (origin, d),
            None => (
                self.inv_view.transform_point3(origin),
                self.inv_view.transform_vector3(d),
            ),
        };
        // Scaled first: the eye-space direction of a tiny field of view has huge components.
        let d = d / d.abs().max_element();
        (origin.as_vec3(), d.normalize().as_vec3())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Camera as SceneCamera;

    #[test]
    fn centre_ray_looks_at_the_target_and_corners_span_the_fov() {
        let mut scene = Scene::default();
        scene.settings.width = 2;
        scene.settings.height = 2;
        let cam = Camera::new(&scene);
        // Default camera: eye (0,0,5) looking at the origin, 45° vertical FOV.
        let (o, d) = cam.ray(1, 1, [0.0, 0.0]);
        assert!((d - Vec3::new(0.0, 0.0, -1.0)).length() < 1e-6, "{d}");
        assert!((o.z - 4.9).abs() < 1e-5, "{o}");
        let (_, top) = cam.ray(1, 0, [0.0, 0.0]);
        let half = top.y.atan2(-top.z).to_degrees();
        assert!((half - 22.5).abs() < 1e-4, "{half}");
    }

    /// Near planes down to f32's smallest numbers and fields of view down to 1e-30°: rays are
    /// finite, start at the eye (as near as f32 tells) and span the field of view.
    #[test]
    fn extreme_near_planes_and_fields_of_view_give_finite_rays() {
        for (fovy, near) in [
            (45.0f32, 1e-20f32),
            (45.0, 1e-30),
            (45.0, 1e-38),
            (45.0, 1e-45),
            (1e-30, 0.1),
            (1e-30, 1e-30),
            (170.0, 1e-30),
        ] {
            let mut scene = Scene::default();
            scene.settings.width = 4;
            scene.settings.height = 4;
            let eye = Vec3::new(1.0, 2.0, 5.0);
            scene.camera = SceneCamera::LookAt {
                eye,
                target: Vec3::new(1.0, 2.0, 0.0),
                up: Vec3::Y,
                fovy_deg: fovy,
                near,
                far: 100.0,
            };
            let cam = Camera::new(&scene);
            let (o, d) = cam.ray(2, 0, [0.0, 0.0]);
            let case = format!("fovy {fovy} near {near}: {o} {d}");
            assert!(o.is_finite() && d.is_finite(), "{case}");
            assert!((d.length() - 1.0).abs() < 1e-6, "{case}");
            assert!((o - eye).length() <= near * 4.0 + 1e-6, "{case}");
            // The top edge of the image is half the field of view above the axis.
            let half = (d.y as f64).atan2(-d.z as f64).to_degrees();
            let want = fovy as f64 / 2.0;
            assert!((half / want - 1.0).abs() < 1e-4, "{case}: {half}°");
        }
    }
}
