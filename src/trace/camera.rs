//! The pinhole camera of the raster path: rays through the inverse of exactly
//! `projection(aspect) · view`, so both renderers see the same pixel centres. Pixel `(x, y)`
//! covers `[x, x+1) × [y, y+1)` with row 0 at the top (NDC `y = +1`); each sample is uniform in
//! its pixel (a box filter). Rays start on the near plane, as the raster clips there.

use glam::{DMat4, DVec4, Vec3};

use crate::scene::Scene;

pub struct Camera {
    inv_view_proj: DMat4,
    width: f64,
    height: f64,
}

impl Camera {
    pub fn new(scene: &Scene) -> Self {
        let s = &scene.settings;
        let view = scene.camera.view().as_dmat4();
        let proj = scene.camera.projection(s.aspect()).as_dmat4();
        Self {
            inv_view_proj: (proj * view).inverse(),
            width: s.width as f64,
            height: s.height as f64,
        }
    }

    /// The ray through film position `(x + u₀, y + u₁)` in pixels: origin and unit direction.
    pub fn ray(&self, x: u32, y: u32, u: [f32; 2]) -> (Vec3, Vec3) {
        let nx = 2.0 * (x as f64 + u[0] as f64) / self.width - 1.0;
        let ny = 1.0 - 2.0 * (y as f64 + u[1] as f64) / self.height;
        let unproject = |z: f64| {
            let p = self.inv_view_proj * DVec4::new(nx, ny, z, 1.0);
            p.truncate() / p.w
        };
        // NDC z = 0 rather than the far plane, which may be at infinity.
        let near = unproject(-1.0);
        let mid = unproject(0.0);
        let d = (mid - near).normalize();
        (near.as_vec3(), d.as_vec3())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
