//! The acceleration structure: an obvhs compressed wide BVH (CWBVH, Ylitie et al. 2017), built in
//! parallel, with the triangles reordered by `primitive_indices` so that traversal indexes them
//! directly, and the watertight test of [`super::triangle`] in the traversal callback.
//!
//! Robustness at any scene scale: obvhs's node test clamps `t` below at a fixed `1e-4` and
//! inverts direction components below `f32::EPSILON` to a finite value. Both would cull real
//! hits in tiny scenes or for axis-parallel rays, so the BVH lives in a frame scaled by a power
//! of two (exact in floating point) that brings the scene to about 16 units (so `1e-4` is
//! 6·10⁻⁶ of its size, and obvhs's debug validation, absolute to 1e-5, holds), node boxes are
//! built from triangle bounds padded by a few ulps, and inverse directions are formed here.

use std::time::{Duration, Instant};

use glam::{UVec2, Vec3, Vec3A};
use obvhs::{
    BvhBuildParams, aabb::Aabb, cwbvh::CwBvh, cwbvh::builder::build_cwbvh, ray::Ray, traverse,
};

use rayon::prelude::*;

use super::node::NodeRay;
use super::triangle::{RayFrame, TriangleLanes, intersect_k, to_lanes};

/// Scene extent that the BVH frame is scaled to (2⁴): large against obvhs's fixed `1e-4` node
/// epsilon, small enough for its debug validation's absolute 1e-5 tolerance.
const TARGET_EXTENT_LOG2: i32 = 4;

/// From this many triangles on, the BVH is built with obvhs's `very_fast_build` preset instead
/// of `medium_build`. On 2 cores, 1M triangles take about 0.66 CPU-s with `medium_build` and
/// 0.41 with `very_fast_build` (no post-collapse reinsertion, PLOC's minimum search distance),
/// and on the benchmark's 160k-triangle sphere both trace within 1 % of each other (callgrind
/// instruction counts); below the threshold the build is short next to any render anyway.
const LARGE_SCENE_TRIANGLES: usize = 1 << 18;

fn build_params(triangles: usize) -> BvhBuildParams {
    if triangles >= LARGE_SCENE_TRIANGLES {
        BvhBuildParams::very_fast_build()
    } else {
        BvhBuildParams::medium_build()
    }
}

/// A closest hit: the (reordered) triangle index, the world-space distance and barycentrics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    pub prim: u32,
    pub t: f32,
    pub b: [f32; 3],
}

pub struct Accel {
    bvh: CwBvh,
    /// Triangles in BVH order, in the scaled frame, laid out for the test.
    tris: Vec<TriangleLanes>,
    scale: f32,
    inv_scale: f32,
    pub build_time: Duration,
}

impl Accel {
    /// Builds the BVH over world-space triangles. Returns it with the order in which the caller
    /// must lay out its per-triangle data: BVH triangle `i` is input triangle `order[i]`.
    pub fn build(triangles: &[[Vec3; 3]]) -> (Self, Vec<u32>) {
        let start = Instant::now();
        let (lo, hi) = triangles.iter().flatten().fold(
            (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
            |(lo, hi), &p| (lo.min(p), hi.max(p)),
        );
        let extent = (hi - lo).max_element();
        let scale = if triangles.is_empty() || extent.is_nan() || extent <= 0.0 {
            1.0
        } else {
            let max_abs = lo.abs().max(hi.abs()).max_element();
            let mut k = TARGET_EXTENT_LOG2 - extent.log2().ceil() as i32;
            // Keep scaled coordinates comfortably finite.
            while k > 0 && max_abs * 2f32.powi(k) > 1e30 {
                k -= 1;
            }
            2f32.powi(k.clamp(-100, 100))
        };
        let scaled: Vec<[Vec3A; 3]> = triangles
            .par_iter()
            .map(|t| t.map(|p| Vec3A::from(p * scale)))
            .collect();
        if scaled.is_empty() {
            return (
                Self {
                    bvh: CwBvh::default(),
                    tris: Vec::new(),
                    scale,
                    inv_scale: 1.0 / scale,
                    build_time: start.elapsed(),
                },
                Vec::new(),
            );
        }
        let boxes: Vec<Aabb> = scaled.par_iter().map(padded_bounds).collect();
        let bvh = build_cwbvh(&boxes, build_params(scaled.len()), &mut Duration::default());
        let order = bvh.primitive_indices.clone();
        let tris = order
            .par_iter()
            .map(|&i| to_lanes(&scaled[i as usize]))
            .collect();
        (
            Self {
                bvh,
                tris,
                scale,
                inv_scale: 1.0 / scale,
                build_time: start.elapsed(),
            },
            order,
        )
    }

    pub fn triangle_count(&self) -> usize {
        self.tris.len()
    }

    /// Bytes held by the BVH nodes, index list and triangles.
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of_val(self.bvh.nodes.as_slice())
            + std::mem::size_of_val(self.bvh.primitive_indices.as_slice())
            + std::mem::size_of_val(self.tris.as_slice())
    }

    fn ray(&self, origin: Vec3, dir: Vec3, t_max: f32) -> (Ray, RayFrame) {
        let o = Vec3A::from(origin * self.scale);
        let d = Vec3A::from(dir);
        // The sign must agree with obvhs's `direction < 0` octant test, also for -0.0.
        let inv = |c: f32| {
            let m = c.abs().max(1e-20);
            if c < 0.0 { -1.0 / m } else { 1.0 / m }
        };
        let ray = Ray {
            origin: o,
            direction: d,
            inv_direction: Vec3A::new(inv(d.x), inv(d.y), inv(d.z)),
            tmin: 0.0,
            tmax: t_max * self.scale,
        };
        (ray, RayFrame::new(o, d))
    }

    /// The closest hit along `origin + t·dir`, `0 < t < t_max`; `dir` should be unit length.
    pub fn closest_hit(&self, origin: Vec3, dir: Vec3, t_max: f32) -> Option<Hit> {
        let (ray, frame) = self.ray(origin, dir, t_max);
        match frame.kz {
            0 => self.closest::<0>(ray, &frame),
            1 => self.closest::<1>(ray, &frame),
            _ => self.closest::<2>(ray, &frame),
        }
    }

    /// True when anything lies along `origin + t·dir` for `0 < t < t_max`.
    pub fn occluded(&self, origin: Vec3, dir: Vec3, t_max: f32) -> bool {
        let (ray, frame) = self.ray(origin, dir, t_max);
        match frame.kz {
            0 => self.any::<0>(ray, &frame),
            1 => self.any::<1>(ray, &frame),
            _ => self.any::<2>(ray, &frame),
        }
    }

    fn closest<const KZ: usize>(&self, mut ray: Ray, frame: &RayFrame) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        let node_ray = NodeRay::new(&ray);
        let mut state = self.bvh.new_traversal(ray.direction);
        let mut node;
        traverse!(
            self.bvh,
            node,
            state,
            node_ray.intersect(node, state.oct_inv4, ray.tmax),
            {
                let id = state.primitive_id;
                if let Some(h) = intersect_k::<KZ>(frame, &self.tris[id as usize], ray.tmax) {
                    ray.tmax = h.t;
                    best = Some(Hit {
                        prim: id,
                        t: h.t,
                        b: h.b,
                    });
                }
            }
        );
        best.map(|h| Hit {
            t: h.t * self.inv_scale,
            ..h
        })
    }

    fn any<const KZ: usize>(&self, ray: Ray, frame: &RayFrame) -> bool {
        let node_ray = NodeRay::new(&ray);
        let mut state = self.bvh.new_traversal(ray.direction);
        let mut node;
        let mut hit = false;
        traverse!(
            self.bvh,
            node,
            state,
            node_ray.intersect(node, state.oct_inv4, ray.tmax),
            {
                if intersect_k::<KZ>(frame, &self.tris[state.primitive_id as usize], ray.tmax)
                    .is_some()
                {
                    hit = true;
                    // A `break` here leaves only the macro's loop over this leaf's primitives:
                    // empty the traversal state so that its outer loop ends too, instead of
                    // visiting every remaining node along the ray.
                    state.stack.clear();
                    state.current_group = glam::UVec2::ZERO;
                    break;
                }
            }
        );
        hit
    }
}

/// Triangle bounds grown by a few ulps of their largest coordinate, so that the quantised node
/// boxes and the slab test cannot cull a ray that the watertight test would accept.
fn padded_bounds(t: &[Vec3A; 3]) -> Aabb {
    let lo = t[0].min(t[1]).min(t[2]);
    let hi = t[0].max(t[1]).max(t[2]);
    let pad = lo.abs().max(hi.abs()).max_element() * (4.0 * f32::EPSILON) + f32::MIN_POSITIVE;
    Aabb::new(lo - pad, hi + pad)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad(scale: f32) -> Vec<[Vec3; 3]> {
        let p = |x: f32, y: f32| Vec3::new(x * scale, y * scale, 0.0);
        vec![
            [p(-1.0, -1.0), p(1.0, -1.0), p(1.0, 1.0)],
            [p(-1.0, -1.0), p(1.0, 1.0), p(-1.0, 1.0)],
        ]
    }

    #[test]
    fn hits_at_every_scale_and_reports_world_distance() {
        for scale in [1e-4, 1.0, 1e5] {
            let (accel, order) = Accel::build(&quad(scale));
            assert_eq!(order.len(), 2);
            let o = Vec3::new(0.1 * scale, 0.2 * scale, 3.0 * scale);
            let h = accel.closest_hit(o, -Vec3::Z, f32::INFINITY).expect("hit");
            assert!((h.t / (3.0 * scale) - 1.0).abs() < 1e-5, "{scale}: {}", h.t);
            assert!(accel.occluded(o, -Vec3::Z, 4.0 * scale));
            assert!(!accel.occluded(o, -Vec3::Z, 2.9 * scale));
            assert!(accel.closest_hit(o, Vec3::Z, f32::INFINITY).is_none());
        }
    }

    #[test]
    fn axis_parallel_rays_near_a_box_face_still_hit() {
        // A wall at z = 0 spanning x in [-1, 1]; a ray at x just inside the edge, along -z.
        let (accel, _) = Accel::build(&quad(1.0));
        let x = 1.0f32.next_down();
        assert!(
            accel
                .closest_hit(Vec3::new(x, 0.0, 1.0), -Vec3::Z, f32::INFINITY)
                .is_some()
        );
    }

    #[test]
    fn single_and_duplicated_triangles_build_and_hit() {
        let one = vec![quad(1.0)[0]];
        let (accel, order) = Accel::build(&one);
        assert_eq!(order, vec![0]);
        let o = Vec3::new(0.5, -0.5, 1.0);
        assert!(accel.closest_hit(o, -Vec3::Z, f32::INFINITY).is_some());
        let twice = vec![one[0], one[0], one[0]];
        let (accel, _) = Accel::build(&twice);
        assert!(accel.occluded(o, -Vec3::Z, 2.0));
    }

    #[test]
    fn empty_scene_misses() {
        let (accel, _) = Accel::build(&[]);
        assert!(
            accel
                .closest_hit(Vec3::ZERO, Vec3::X, f32::INFINITY)
                .is_none()
        );
        assert!(!accel.occluded(Vec3::ZERO, Vec3::X, f32::INFINITY));
    }
}
