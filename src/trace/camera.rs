//! The pinhole camera of the raster path: rays through the inverse of exactly
//! `projection(aspect) · view`, so both renderers see the same pixel centres. Pixel `(x, y)`
//! covers `[x, x+1) × [y, y+1)` with row 0 at the top (NDC `y = +1`); each sample is uniform in
//! its pixel (a box filter). Rays start on the near plane, as the raster clips there.
//!
//! A ray is found in eye space and then moved to the world, in `f64`: the two inverses kept
//! apart, so that a near plane at 1e-30 of the eye's distance from the origin is not lost in
//! the eye's translation (see [`Camera::ray`]). For every projection whose inverse gives all
//! pixels the same `w` (perspective and orthographic ones, so every `look_at` camera), the
//! world-space origin and direction are affine in the film position: they are worked out once
//! per camera from the same equations and each ray costs two 3-vector sums and a
//! normalisation (the general path took 5 % of a Cornell box render, most of it in the
//! chain of divisions).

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
    /// The rays as affine functions of the film position, when they are.
    affine: Option<AffineRays>,
}

/// Origin and direction at film position `(px, py)` (pixels): `o + px·o_x + py·o_y` and the
/// normalised `d + px·d_x + py·d_y`. The direction's terms are scaled by one power of two so
/// that `d` is near unit length: the same direction, with no overflow in its length for a tiny
/// field of view.
struct AffineRays {
    o: DVec3,
    o_x: DVec3,
    o_y: DVec3,
    d: DVec3,
    d_x: DVec3,
    d_y: DVec3,
}

impl Camera {
    pub fn new(scene: &Scene) -> Self {
        let s = &scene.settings;
        let view = scene.camera.view().as_dmat4();
        let proj = scene.camera.projection(s.aspect()).as_dmat4();
        let affine = view.row(3) == DVec4::W;
        let mut camera = Self {
            inv_proj: proj.inverse(),
            inv_view: view.inverse(),
            inv_view_proj: (!affine).then(|| (proj * view).inverse()),
            width: s.width as f64,
            height: s.height as f64,
            affine: None,
        };
        camera.affine = camera.affine_rays();
        camera
    }

    /// The ray through film position `(x + u₀, y + u₁)` in pixels: origin and unit direction.
    pub fn ray(&self, x: u32, y: u32, u: [f32; 2]) -> (Vec3, Vec3) {
        let (px, py) = (x as f64 + u[0] as f64, y as f64 + u[1] as f64);
        match &self.affine {
            Some(a) => {
                let origin = a.o + a.o_x * px + a.o_y * py;
                let d = a.d + a.d_x * px + a.d_y * py;
                (origin.as_vec3(), d.normalize().as_vec3())
            }
            None => self.projective_ray(px, py),
        }
    }

    /// [`Camera::ray`] for any projection, from the inverse matrices at each ray.
    fn projective_ray(&self, px: f64, py: f64) -> (Vec3, Vec3) {
        let nx = 2.0 * px / self.width - 1.0;
        let ny = 1.0 - 2.0 * py / self.height;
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
        let (origin, d) = (self.point_to_world(origin), self.vector_to_world(d));
        // Scaled first: the eye-space direction of a tiny field of view has huge components.
        let d = d / d.abs().max_element();
        (origin.as_vec3(), d.normalize().as_vec3())
    }

    /// An eye-space point in the world (unchanged with a projective view, whose inverse
    /// already ends in the world).
    fn point_to_world(&self, p: DVec3) -> DVec3 {
        match self.inv_view_proj {
            Some(_) => p,
            None => self.inv_view.transform_point3(p),
        }
    }

    /// An eye-space direction in the world (see [`Camera::point_to_world`]).
    fn vector_to_world(&self, v: DVec3) -> DVec3 {
        match self.inv_view_proj {
            Some(_) => v,
            None => self.inv_view.transform_vector3(v),
        }
    }

    /// [`AffineRays`] from the equations of [`Camera::projective_ray`], when `a.w` and
    /// `(a − b).w` do not depend on the pixel (the inverse's last row has no x or y term):
    /// `a = X·nx + Y·ny + W` and `b = Z` for the inverse's columns, so the origin
    /// `(a − b).xyz / (a − b).w` and the direction `Z.xyz·a.w − a.xyz·Z.w` are affine in
    /// `(nx, ny)`, and so in the film position; the view's inverse is affine too.
    fn affine_rays(&self) -> Option<AffineRays> {
        let inv = self.inv_view_proj.unwrap_or(self.inv_proj);
        let [x, y, z, w] = [inv.x_axis, inv.y_axis, inv.z_axis, inv.w_axis];
        let near_w = w.w - z.w;
        if x.w != 0.0 || y.w != 0.0 || near_w == 0.0 || !inv.is_finite() {
            return None;
        }
        let (a_w, b_w) = (w.w, z.w);
        // Eye-space (or world-space, with a projective view) terms in (1, nx, ny).
        let o = [
            (w.truncate() - z.truncate()) / near_w,
            x.truncate() / near_w,
            y.truncate() / near_w,
        ];
        let d = [
            z.truncate() * a_w - w.truncate() * b_w,
            -x.truncate() * b_w,
            -y.truncate() * b_w,
        ];
        let vector = |v| self.vector_to_world(v);
        let (o, o_nx, o_ny) = (self.point_to_world(o[0]), vector(o[1]), vector(o[2]));
        let (d, d_nx, d_ny) = (vector(d[0]), vector(d[1]), vector(d[2]));
        // nx = 2·px/width − 1 and ny = 1 − 2·py/height.
        let (sx, sy) = (2.0 / self.width, -2.0 / self.height);
        let scale = d.abs().max_element().max(d_nx.abs().max_element());
        if !(scale > 0.0 && scale.is_finite()) {
            return None;
        }
        let unit = 2f64.powi(-scale.log2().round() as i32);
        let rays = AffineRays {
            o: o - o_nx + o_ny,
            o_x: o_nx * sx,
            o_y: o_ny * sy,
            d: (d - d_nx + d_ny) * unit,
            d_x: d_nx * (sx * unit),
            d_y: d_ny * (sy * unit),
        };
        let finite = [rays.o, rays.o_x, rays.o_y, rays.d, rays.d_x, rays.d_y]
            .iter()
            .all(|v| v.is_finite());
        finite.then_some(rays)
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
            assert!(cam.affine.is_some(), "{case}: not on the affine path");
            assert!(o.is_finite() && d.is_finite(), "{case}");
            assert!((d.length() - 1.0).abs() < 1e-6, "{case}");
            assert!((o - eye).length() <= near * 4.0 + 1e-6, "{case}");
            // The top edge of the image is half the field of view above the axis.
            let half = (d.y as f64).atan2(-d.z as f64).to_degrees();
            let want = fovy as f64 / 2.0;
            assert!((half / want - 1.0).abs() < 1e-4, "{case}: {half}°");
        }
    }

    /// The affine rays are the matrix equations' rays (to f32's rounding) for perspective and
    /// orthographic cameras, tiny and huge fields of view and film positions all over the image;
    /// a projection or a view whose `w` varies over the image keeps the matrix path.
    #[test]
    fn affine_rays_are_the_matrix_equations_rays() {
        let look = |eye: Vec3, fovy_deg: f32, near: f32| SceneCamera::LookAt {
            eye,
            target: Vec3::new(0.3, -0.2, 0.1),
            up: Vec3::Y,
            fovy_deg,
            near,
            far: 50.0,
        };
        let view =
            glam::camera::rh::view::look_at_mat4(Vec3::new(2.0, 1.0, 4.0), Vec3::ZERO, Vec3::Y);
        let ortho = glam::camera::rh::proj::opengl::orthographic(-2.0, 3.0, -1.5, 1.0, 0.5, 20.0);
        let mut projective_view = view;
        projective_view.x_axis.w = 0.01;
        let cameras = [
            look(Vec3::new(0.0, 0.0, 5.0), 45.0, 0.1),
            look(Vec3::new(1e4, -3e3, 2e4), 0.01, 1e-3),
            look(Vec3::new(-1.0, 2.0, 0.5), 170.0, 1e-6),
            SceneCamera::Matrices {
                view,
                projection: ortho,
            },
        ];
        for camera in cameras {
            let mut scene = Scene::default();
            scene.settings.width = 97;
            scene.settings.height = 61;
            scene.camera = camera.clone();
            let cam = Camera::new(&scene);
            assert!(cam.affine.is_some(), "{camera:?}: not on the affine path");
            for k in 0..500u32 {
                let (x, y) = (k * 37 % 97, k * 13 % 61);
                let u = [(k % 7) as f32 / 7.0, (k % 11) as f32 / 11.0];
                let (o, d) = cam.ray(x, y, u);
                let (want_o, want_d) =
                    cam.projective_ray(x as f64 + u[0] as f64, y as f64 + u[1] as f64);
                let case = format!(
                    "{camera:?} pixel ({x}, {y}) + {u:?}: {o} {d} against {want_o} {want_d}"
                );
                assert!((d - want_d).length() < 1e-6, "{case}");
                assert!(
                    (o - want_o).length() <= 1e-6 * (1.0 + want_o.length()),
                    "{case}"
                );
            }
        }
        // A projection whose w varies over the image, and a view with a projective part.
        let mut skewed = glam::camera::rh::proj::opengl::perspective(0.8, 1.0, 0.1, 30.0);
        skewed.x_axis.w = 0.2;
        let perspective = glam::camera::rh::proj::opengl::perspective(0.8, 1.5, 0.1, 30.0);
        for (view, projection) in [
            (glam::Mat4::IDENTITY, skewed),
            (projective_view, perspective),
        ] {
            let scene = Scene {
                camera: SceneCamera::Matrices { view, projection },
                ..Scene::default()
            };
            assert!(Camera::new(&scene).affine.is_none());
        }
    }
}
