//! The shadow mask: per pixel, 1 where some light that the local model uses at the visible
//! surface point is blocked by other geometry, 0 elsewhere. The local model lights every
//! surface facing a light, so these are the pixels where it must be too bright.
//!
//! Computed with the path tracer's public [`Accel`]: one ray through each pixel centre (the same
//! pinhole as both renderers: the inverse of `projection · view`), then one shadow ray per
//! OpenGL light that would reach the point (non-zero diffuse or specular, on the side of the
//! surface the eye sees, inside the spot cone). Emissive surfaces are not lights of the local
//! model and are not tested.

use glam::{DMat4, DVec4, Vec3, Vec4};

use crate::image::Image;
use crate::scene::{LightKind, Scene};
use crate::trace::Accel;

/// The mask and how much of the visible surface it covers.
#[derive(Debug, Clone, PartialEq)]
pub struct ShadowMask {
    /// 1 (white) where shadowed, 0 elsewhere; alpha 1.
    pub image: Image,
    /// Pixels whose centre sees a surface.
    pub surface_pixels: usize,
    /// Of those, pixels in the shadow of at least one light.
    pub shadowed_pixels: usize,
    /// The lights tested: enabled OpenGL lights with some diffuse or specular. With none (a
    /// scene lit by emissive surfaces only) the mask does not apply and is all black.
    pub lights: usize,
}

/// Computes the [`ShadowMask`] of `scene` at its image size.
pub fn shadow_mask(scene: &Scene) -> ShadowMask {
    let (w, h) = (scene.settings.width, scene.settings.height);
    let mut tris = Vec::new();
    for o in &scene.objects {
        for t in 0..o.mesh.triangle_count() {
            tris.push(o.mesh.triangle(t).map(|p| o.transform.transform_point3(p)));
        }
    }
    let (lo, hi) = tris.iter().flatten().fold(
        (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    );
    // Shadow rays leave this far off the surface: well above f32 rounding of the hit point.
    let extent = if tris.is_empty() {
        1.0
    } else {
        (hi - lo)
            .max_element()
            .max(lo.abs().max(hi.abs()).max_element())
    };
    let eps = 1e-4 * extent.max(f32::MIN_POSITIVE);
    let (accel, order) = Accel::build(&tris);
    let view = scene.camera.view();
    let lights: Vec<_> = scene
        .enabled_lights()
        .filter(|l| l.diffuse.max_element() > 0.0 || l.specular.max_element() > 0.0)
        .map(|l| l.in_world(view))
        .collect();
    let inv =
        (scene.camera.projection(scene.settings.aspect()).as_dmat4() * view.as_dmat4()).inverse();

    let mut image = Image::new(w, h, Vec4::new(0.0, 0.0, 0.0, 1.0));
    let (mut surface_pixels, mut shadowed_pixels) = (0, 0);
    for y in 0..h {
        for x in 0..w {
            let (o, d) = pixel_ray(&inv, w, h, x, y);
            let Some(hit) = accel.closest_hit(o, d, f32::INFINITY) else {
                continue;
            };
            surface_pixels += 1;
            let [a, b, c] = tris[order[hit.prim as usize] as usize];
            let mut n = (b - a).cross(c - a).normalize_or_zero();
            if n.dot(d) > 0.0 {
                n = -n;
            }
            let p = o + d * hit.t;
            let start = p + n * eps;
            let shadowed = lights.iter().any(|l| {
                let (wi, dist) = match l.kind {
                    LightKind::Directional { direction } => (direction, f32::INFINITY),
                    LightKind::Point { position } => {
                        let v = position - start;
                        let dist = v.length();
                        if dist.is_nan() || dist <= eps {
                            return false;
                        }
                        (v / dist, dist)
                    }
                };
                if wi.dot(n) <= 0.0 {
                    return false;
                }
                if l.light.is_spot() {
                    let cos = (-wi).dot(l.spot_direction);
                    if cos < l.light.spot.cutoff_deg.to_radians().cos() {
                        return false;
                    }
                }
                let t_max = if dist.is_finite() { dist - eps } else { dist };
                accel.occluded(start, wi, t_max)
            });
            if shadowed {
                shadowed_pixels += 1;
                image.set(x, y, Vec4::ONE);
            }
        }
    }
    ShadowMask {
        image,
        surface_pixels,
        shadowed_pixels,
        lights: lights.len(),
    }
}

/// The ray through the centre of pixel `(x, y)` (row 0 at the top): from the near plane, unit.
fn pixel_ray(inv_view_proj: &DMat4, w: u32, h: u32, x: u32, y: u32) -> (Vec3, Vec3) {
    let nx = 2.0 * (x as f64 + 0.5) / w as f64 - 1.0;
    let ny = 1.0 - 2.0 * (y as f64 + 0.5) / h as f64;
    let unproject = |z: f64| {
        let p = *inv_view_proj * DVec4::new(nx, ny, z, 1.0);
        p.truncate() / p.w
    };
    let near = unproject(-1.0);
    let d = (unproject(0.0) - near).normalize();
    (near.as_vec3(), d.as_vec3())
}
