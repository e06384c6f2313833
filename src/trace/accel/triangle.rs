//! The watertight ray/triangle test of Woop, Benthin and Wald, "Watertight Ray/Triangle
//! Intersection" (JCGT 2013, <https://jcgt.org/published/0002/01/05/>), with pbrt-v4's
//! conservative bound on `t` and its floating-point error bounds for the hit point, which
//! [`offset_ray_origin`] uses to start secondary rays outside the surface at any scene scale.
//!
//! The per-ray part ([`RayFrame`]) is shared with the 4-wide form in [`super::block`] that the
//! traversal runs; the scalar test here is its specification, which the block's unit test
//! checks lane by lane.

use glam::{DVec3, Vec3, Vec3A};

/// `γ(n) = n·ε / (1 − n·ε)` with `ε` half an ulp of 1 (Higham; pbrt-v4 §6.8).
#[inline(always)]
pub fn gamma(n: i32) -> f32 {
    let e = f32::EPSILON * 0.5;
    (n as f32 * e) / (1.0 - n as f32 * e)
}

/// The per-ray part of the test: the axis permutation that makes `z` the dominant direction
/// axis and the shear that maps the direction onto `+z`.
#[derive(Debug, Clone, Copy)]
pub struct RayFrame {
    pub origin: Vec3A,
    /// The dominant axis; the permutation is `(kz+1, kz+2, kz) mod 3`.
    pub kz: usize,
    pub sx: f32,
    pub sy: f32,
    pub sz: f32,
}

impl RayFrame {
    pub fn new(origin: Vec3A, dir: Vec3A) -> Self {
        let a = dir.abs();
        let kz = if a.x > a.y {
            if a.x > a.z { 0 } else { 2 }
        } else if a.y > a.z {
            1
        } else {
            2
        };
        let kx = (kz + 1) % 3;
        let ky = (kx + 1) % 3;
        let d = [dir[kx], dir[ky], dir[kz]];
        // One division: any shear constants work, as long as every triangle sees the same.
        let sz = 1.0 / d[2];
        Self {
            origin,
            kz,
            sx: -d[0] * sz,
            sy: -d[1] * sz,
            sz,
        }
    }
}

/// A triangle laid out for the test: `[xs, ys, zs]`, lane `i` of each holding vertex `i`, so
/// that the ray's axis permutation is a choice of array and the shear and edge functions of all
/// three vertices are single SIMD operations.
#[cfg(test)]
pub type TriangleLanes = [Vec3A; 3];

/// The vertices `p` as [`TriangleLanes`].
#[cfg(test)]
pub fn to_lanes(p: &[Vec3A; 3]) -> TriangleLanes {
    [
        Vec3A::new(p[0].x, p[1].x, p[2].x),
        Vec3A::new(p[0].y, p[1].y, p[2].y),
        Vec3A::new(p[0].z, p[1].z, p[2].z),
    ]
}

/// A hit: distance along the ray and barycentric coordinates (`b0` weights vertex 0).
#[cfg(test)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriangleHit {
    pub t: f32,
    pub b: [f32; 3],
}

/// Intersects the ray with triangle `p` for `t` in `(0, t_max)`; both faces count.
#[cfg(test)]
pub fn intersect(ray: &RayFrame, p: &[Vec3A; 3], t_max: f32) -> Option<TriangleHit> {
    let lanes = to_lanes(p);
    match ray.kz {
        0 => intersect_k::<0>(ray, &lanes, t_max),
        1 => intersect_k::<1>(ray, &lanes, t_max),
        _ => intersect_k::<2>(ray, &lanes, t_max),
    }
}

/// [`intersect`] for a ray whose dominant axis is `KZ` (traversal dispatches once per ray). The
/// lane operations are the scalar test's, in the same order, so results are identical.
#[cfg(test)]
#[inline(always)]
pub fn intersect_k<const KZ: usize>(
    ray: &RayFrame,
    tri: &TriangleLanes,
    t_max: f32,
) -> Option<TriangleHit> {
    let (kx, ky) = ((KZ + 1) % 3, (KZ + 2) % 3);
    let o = ray.origin;
    let z = tri[KZ] - Vec3A::splat(o[KZ]);
    let x = (tri[kx] - Vec3A::splat(o[kx])) + Vec3A::splat(ray.sx) * z;
    let y = (tri[ky] - Vec3A::splat(o[ky])) + Vec3A::splat(ray.sy) * z;
    // Lane i: x[i+1]·y[i+2] − y[i+1]·x[i+2].
    use glam::Vec3Swizzles;
    let e = x.yzx() * y.zxy() - y.yzx() * x.zxy();
    let mut p0 = Vec3A::new(x.x, y.x, z.x);
    let mut p1 = Vec3A::new(x.y, y.y, z.y);
    let mut p2 = Vec3A::new(x.z, y.z, z.z);
    let (mut e0, mut e1, mut e2) = (e.x, e.y, e.z);
    // An edge function of exactly zero may be a rounding artefact: decide it in f64 so that a
    // ray through a shared edge hits exactly one of the two triangles.
    if e0 == 0.0 || e1 == 0.0 || e2 == 0.0 {
        let (x0, y0) = (p0.x as f64, p0.y as f64);
        let (x1, y1) = (p1.x as f64, p1.y as f64);
        let (x2, y2) = (p2.x as f64, p2.y as f64);
        e0 = (x1 * y2 - y1 * x2) as f32;
        e1 = (x2 * y0 - y2 * x0) as f32;
        e2 = (x0 * y1 - y0 * x1) as f32;
    }
    if (e0 < 0.0 || e1 < 0.0 || e2 < 0.0) && (e0 > 0.0 || e1 > 0.0 || e2 > 0.0) {
        return None;
    }
    let det = e0 + e1 + e2;
    if det == 0.0 {
        return None;
    }
    p0.z *= ray.sz;
    p1.z *= ray.sz;
    p2.z *= ray.sz;
    let t_scaled = e0 * p0.z + e1 * p1.z + e2 * p2.z;
    if det < 0.0 && (t_scaled >= 0.0 || t_scaled < t_max * det) {
        return None;
    }
    if det > 0.0 && (t_scaled <= 0.0 || t_scaled > t_max * det) {
        return None;
    }
    let inv_det = 1.0 / det;
    let t = t_scaled * inv_det;
    if t.is_nan() || t >= t_max {
        return None;
    }
    // Conservatively reject hits whose t is not provably positive (pbrt-v4 §6.8.4).
    let max_zt = p0.z.abs().max(p1.z.abs()).max(p2.z.abs());
    let delta_z = gamma(3) * max_zt;
    let max_xt = p0.x.abs().max(p1.x.abs()).max(p2.x.abs());
    let max_yt = p0.y.abs().max(p1.y.abs()).max(p2.y.abs());
    let delta_x = gamma(5) * (max_xt + max_zt);
    let delta_y = gamma(5) * (max_yt + max_zt);
    let delta_e = 2.0 * (gamma(2) * max_xt * max_yt + delta_y * max_xt + delta_x * max_yt);
    let max_e = e0.abs().max(e1.abs()).max(e2.abs());
    let delta_t =
        3.0 * (gamma(3) * max_e * max_zt + delta_e * max_zt + delta_z * max_e) * inv_det.abs();
    if t <= delta_t {
        return None;
    }
    Some(TriangleHit {
        t,
        b: [e0 * inv_det, e1 * inv_det, e2 * inv_det],
    })
}

/// The hit point from barycentrics (more accurate than `o + t·d`) and its absolute error bound
/// per axis, `γ(7)·Σ|bᵢ·pᵢ|` (pbrt-v4 §6.8.5).
pub fn hit_point(p: &[Vec3; 3], b: [f32; 3]) -> (Vec3, Vec3) {
    let point = b[0] * p[0] + b[1] * p[1] + b[2] * p[2];
    let abs_sum = (b[0] * p[0]).abs() + (b[1] * p[1]).abs() + (b[2] * p[2]).abs();
    (point, gamma(7) * abs_sum)
}

/// Moves `p` (with per-axis error `err`) along the geometric normal `n` to the side of `w`, far
/// enough that the new origin is outside the surface's error box, rounding away from it
/// (pbrt-v4's `OffsetRayOrigin`; Wächter & Binder's scale-independent idea in another form).
pub fn offset_ray_origin(p: Vec3, err: Vec3, n: Vec3, w: Vec3) -> Vec3 {
    let d = n.abs().dot(err);
    let mut offset = d * n;
    if w.dot(n) < 0.0 {
        offset = -offset;
    }
    let mut po = p + offset;
    for i in 0..3 {
        if offset[i] > 0.0 {
            po[i] = po[i].next_up();
        } else if offset[i] < 0.0 {
            po[i] = po[i].next_down();
        }
    }
    po
}

/// Twice the triangle's area, in f64 so that slivers at any scale are measured honestly.
pub fn double_area(p: &[Vec3; 3]) -> f64 {
    let a = p[0].as_dvec3();
    let e1: DVec3 = p[1].as_dvec3() - a;
    let e2: DVec3 = p[2].as_dvec3() - a;
    e1.cross(e2).length()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri() -> [Vec3A; 3] {
        [
            Vec3A::new(-1.0, -1.0, 0.0),
            Vec3A::new(1.0, -1.0, 0.0),
            Vec3A::new(0.0, 1.0, 0.0),
        ]
    }

    #[test]
    fn hits_centre_with_barycentrics_summing_to_one() {
        let r = RayFrame::new(Vec3A::new(0.0, 0.0, 2.0), Vec3A::new(0.0, 0.0, -1.0));
        let h = intersect(&r, &tri(), f32::INFINITY).expect("hit");
        assert!((h.t - 2.0).abs() < 1e-6);
        assert!((h.b.iter().sum::<f32>() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn misses_behind_and_beyond_t_max() {
        let r = RayFrame::new(Vec3A::new(0.0, 0.0, 2.0), Vec3A::new(0.0, 0.0, 1.0));
        assert!(intersect(&r, &tri(), f32::INFINITY).is_none());
        let r = RayFrame::new(Vec3A::new(0.0, 0.0, 2.0), Vec3A::new(0.0, 0.0, -1.0));
        assert!(intersect(&r, &tri(), 1.9).is_none());
    }

    #[test]
    fn shared_edge_is_hit_by_exactly_one_or_both_never_neither() {
        // Two triangles sharing the diagonal of a square; rays along the diagonal.
        let a = [
            Vec3A::new(0.0, 0.0, 0.0),
            Vec3A::new(1.0, 0.0, 0.0),
            Vec3A::new(1.0, 1.0, 0.0),
        ];
        let b = [
            Vec3A::new(0.0, 0.0, 0.0),
            Vec3A::new(1.0, 1.0, 0.0),
            Vec3A::new(0.0, 1.0, 0.0),
        ];
        // Rays aimed exactly at points of the shared edge, from several directions.
        for i in 1..1000 {
            let s = i as f32 / 1000.0;
            for dir in [
                Vec3A::new(0.3, -0.2, -1.0),
                Vec3A::new(-0.7, 0.1, -0.4),
                Vec3A::new(0.01, 0.02, 1.0),
            ] {
                let dir = dir.normalize();
                let o = Vec3A::new(s, s, 0.0) - 1.5 * dir;
                let r = RayFrame::new(o, dir);
                let hit_a = intersect(&r, &a, f32::INFINITY).is_some();
                let hit_b = intersect(&r, &b, f32::INFINITY).is_some();
                assert!(hit_a || hit_b, "gap at s = {s}, dir = {dir}");
            }
        }
    }

    #[test]
    fn offset_origins_never_re_hit_their_own_triangle_at_any_scale() {
        for scale in [1e-4f32, 1.0, 1e5] {
            let p = [
                Vec3::new(1.0, 0.2, 3.0) * scale,
                Vec3::new(2.0, 1.1, 3.5) * scale,
                Vec3::new(1.3, 0.9, 4.7) * scale,
            ];
            let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
            let pa = p.map(Vec3A::from);
            for i in 0..200 {
                let u = (i as f32 + 0.5) / 200.0;
                let b = [u * 0.7, (1.0 - u) * 0.6, 1.0 - u * 0.7 - (1.0 - u) * 0.6];
                let (x, err) = hit_point(&p, b);
                for side in [1.0f32, -1.0] {
                    // Nearly tangent directions on either side.
                    let t = (p[1] - p[0]).normalize();
                    let w = (t + side * 1e-3 * n).normalize();
                    let o = offset_ray_origin(x, err, n, w);
                    let r = RayFrame::new(Vec3A::from(o), Vec3A::from(w));
                    assert!(
                        intersect(&r, &pa, f32::INFINITY).is_none(),
                        "scale {scale}, b {b:?}"
                    );
                }
            }
        }
    }
}
