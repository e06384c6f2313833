//! Where the BVH is built, for scenes whose geometry sits far from most of it (a mesh near the
//! origin and one object at 1e30).
//!
//! Two things go wrong there in `f32`. Scaled so that the whole scene spans 16 units, the near
//! mesh shrinks to 1e-29 and its triangles' edge functions (products of coordinates) underflow,
//! so rays miss it. And obvhs's PLOC merges the pair of neighbours whose union has the least
//! surface area: those areas underflow to 0 as well, every candidate ties, one pair merges per
//! pass, and the build turns quadratic (16k triangles plus a cube at 1e30: 50 s, against
//! 0.03 s with the cube at 1e10).
//!
//! So a *core* is found from a sample of triangles: per axis, the sorted centres split into
//! clusters wherever two neighbours lie more than 2³⁰ median triangle sizes apart, and the
//! cluster with the most triangles is the core's (its centre, and as its spread the largest
//! half-range, or the median triangle size if larger), the core being the cube `64 ×` the
//! spread around the centre. Counting triangles, not quantiles, finds the main cluster
//! whatever share of the scene lies far away. When some triangle leaves the core:
//! - the BVH frame's power-of-two scale is chosen from the extent of the triangles inside the
//!   core instead of the whole scene (still keeping every coordinate below 1e30);
//! - obvhs builds over boxes *warped* per axis by a monotonic map, linear inside the core
//!   (normalised to its spread) and logarithmic outside, so that the core's areas stay near 1
//!   and the farthest box lands within a few hundred units. The tree is a valid tree of the
//!   triangles whatever the map; its boxes are refitted from the real ones afterwards.
//!
//! Scenes without such outliers (every scene of the gallery) build exactly as before.
//!
//! The frame follows the core because no f32 frame holds both ends of such a scene: a triangle
//! test multiplies three coordinates, and a 0.1-unit triangle beside a cube 1e28 across at 1e30
//! spans more than f32's 76 decades. An outlier that is itself that large is then missed (an
//! outlier of ordinary size at 1e30 is degenerate in f32 anyway: its ulp is 7e22).

use glam::{DVec3, Vec3, Vec3A};
use obvhs::{aabb::Aabb, bvh2::Bvh2};
use rayon::prelude::*;

/// Half-size of the core in spreads.
const CORE_SPREADS: f64 = 64.0;
/// Triangles sampled for the core's centre and spread.
const SAMPLE: usize = 4096;
/// Triangle centres further apart than this many typical (median) triangle sizes belong to
/// different clusters. Scenes whose clusters are 1e10 apart at 0.05 per triangle (2e11 sizes)
/// still build quickly without the warp; the build turns quadratic towards 1e30.
const GAP_IN_TRIANGLES: f64 = (1u64 << 30) as f64;

/// The core of a scene: the cube `centre ± half`, `spread` being the unit inside it.
#[derive(Debug, Clone, Copy)]
pub struct Core {
    centre: DVec3,
    spread: f64,
    half: f64,
}

impl Core {
    /// The core of `triangles`, or `None` where every triangle lies inside it (or the scene is
    /// degenerate), and then nothing changes.
    pub fn of(triangles: &[[Vec3; 3]]) -> Option<Self> {
        if triangles.is_empty() {
            return None;
        }
        let step = triangles.len().div_ceil(SAMPLE);
        let sample: Vec<&[Vec3; 3]> = triangles.iter().step_by(step).collect();
        let centres: Vec<DVec3> = sample
            .iter()
            .map(|t| (lo(t).as_dvec3() + hi(t).as_dvec3()) * 0.5)
            .collect();
        let mut sizes: Vec<f64> = sample
            .iter()
            .map(|t| (hi(t) - lo(t)).max_element() as f64)
            .collect();
        let k = sizes.len() / 2;
        let typical = *sizes.select_nth_unstable_by(k, f64::total_cmp).1;
        // Centres further apart than this split the scene into clusters.
        let gap = typical * GAP_IN_TRIANGLES;
        let mut centre = DVec3::ZERO;
        let mut spread = typical;
        for a in 0..3 {
            let mut v: Vec<f64> = centres.iter().map(|c| c[a]).collect();
            v.sort_by(f64::total_cmp);
            let (lo, hi) = largest_cluster(&v, gap);
            centre[a] = 0.5 * (lo + hi);
            spread = spread.max(0.5 * (hi - lo));
        }
        if !(spread > 0.0 && spread.is_finite() && centre.is_finite()) {
            return None;
        }
        let core = Self {
            centre,
            spread,
            half: spread * CORE_SPREADS,
        };
        triangles
            .par_iter()
            .any(|t| !core.holds(lo(t), hi(t)))
            .then_some(core)
    }

    fn holds(&self, lo: Vec3, hi: Vec3) -> bool {
        let (lo, hi) = (lo.as_dvec3() - self.centre, hi.as_dvec3() - self.centre);
        lo.min_element() >= -self.half && hi.max_element() <= self.half
    }

    /// The largest extent of the triangles inside the core, on any axis (0 if none).
    pub fn extent(&self, triangles: &[[Vec3; 3]]) -> f32 {
        let (l, h) = triangles
            .par_iter()
            .filter(|t| self.holds(lo(t), hi(t)))
            .map(|t| (lo(t), hi(t)))
            .reduce(
                || (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
                |a, b| (a.0.min(b.0), a.1.max(b.1)),
            );
        (h - l).max_element().max(0.0)
    }

    /// The map of one coordinate in the BVH frame (`scale`): linear inside the core, in units
    /// of the spread, logarithmic outside; continuous and increasing.
    fn warp(&self, x: f32, axis: usize, scale: f64) -> f32 {
        let d = (x as f64 - self.centre[axis] * scale) / (self.spread * scale);
        let r = d.abs();
        let w = if r <= CORE_SPREADS {
            r
        } else {
            CORE_SPREADS * (1.0 + (r / CORE_SPREADS).ln())
        };
        (w.copysign(d)) as f32
    }

    /// `boxes` (in the BVH frame, whose scale is `scale`) warped for the build.
    pub fn warp_boxes(&self, boxes: &[Aabb], scale: f32) -> Vec<Aabb> {
        let s = scale as f64;
        boxes
            .par_iter()
            .map(|b| {
                let map = |p: Vec3A| Vec3A::from_array([0, 1, 2].map(|a| self.warp(p[a], a, s)));
                Aabb::new(map(b.min), map(b.max))
            })
            .collect()
    }
}

/// Replaces the boxes of a tree built over warped boxes by the real ones: each leaf's is the
/// union of its primitives' `boxes`, each inner node's the union of its children's.
pub fn refit(bvh: &mut Bvh2, boxes: &[Aabb]) {
    let prims = &bvh.primitive_indices;
    bvh.nodes.par_iter_mut().for_each(|node| {
        if node.is_leaf() {
            let first = node.first_index as usize;
            let own = &prims[first..first + node.prim_count as usize];
            let aabb = own
                .iter()
                .fold(Aabb::empty(), |a, &p| a.union(&boxes[p as usize]));
            node.set_aabb(aabb);
        }
    });
    bvh.refit_all();
}

/// The range `[lo, hi]` of the largest run of sorted `values` in which no two neighbours are
/// more than `gap` apart (the first of equal runs). Counting members rather than taking
/// quantiles finds the main cluster whatever share of the scene lies far away.
fn largest_cluster(values: &[f64], gap: f64) -> (f64, f64) {
    let (mut best, mut start) = ((0, 0), 0);
    for i in 0..values.len() {
        let ends = i + 1 == values.len() || {
            let d = values[i + 1] - values[i];
            d > gap || d.is_nan()
        };
        if ends {
            if i + 1 - start > best.1 + 1 - best.0 {
                best = (start, i);
            }
            start = i + 1;
        }
    }
    (values[best.0], values[best.1])
}

fn lo(t: &[Vec3; 3]) -> Vec3 {
    t[0].min(t[1]).min(t[2])
}

fn hi(t: &[Vec3; 3]) -> Vec3 {
    t[0].max(t[1]).max(t[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube(centre: Vec3, half: f32) -> Vec<[Vec3; 3]> {
        let m = crate::scene::primitives::cube(2.0 * half);
        (0..m.triangle_count())
            .map(|t| m.triangle(t).map(|p| p + centre))
            .collect()
    }

    #[test]
    fn a_scene_without_outliers_has_no_core_and_one_with_them_has() {
        let near: Vec<[Vec3; 3]> = (0..50)
            .flat_map(|i| cube(Vec3::new(i as f32 * 3.0, 0.0, 0.0), 0.5))
            .collect();
        assert!(Core::of(&near).is_none());
        let mut far = near.clone();
        far.extend(cube(Vec3::new(0.0, 0.0, -1e30), 1e27));
        let core = Core::of(&far).expect("an outlier");
        let e = core.extent(&far);
        assert!((148.0..150.0).contains(&e), "{e}");
    }

    /// A far share of any size: a fine floor with a sphere of a third as many triangles moved
    /// to x = 1e30 (found by the fuzz campaign: the 10–90 % quantiles then reached the far
    /// sphere, no outlier was seen, and the build took 100 s). The core is the floor's.
    #[test]
    fn the_core_is_the_largest_cluster_whatever_share_lies_far() {
        let floor = crate::scene::primitives::plane(64, 64, 8.0);
        let ball = crate::scene::primitives::uv_sphere(32, 48, 0.5);
        let mut tris: Vec<[Vec3; 3]> = (0..floor.triangle_count())
            .map(|t| floor.triangle(t))
            .collect();
        let n_floor = tris.len();
        tris.extend(
            (0..ball.triangle_count())
                .map(|t| ball.triangle(t).map(|p| p + Vec3::new(1e30, 0.5, 0.2))),
        );
        assert!(tris.len() - n_floor > n_floor / 3, "{}", tris.len());
        let core = Core::of(&tris).expect("the sphere is an outlier");
        let e = core.extent(&tris);
        assert!((7.9..8.1).contains(&e), "the floor's 8 units: {e}");
        assert!(core.holds(Vec3::new(-4.0, 0.0, -4.0), Vec3::new(4.0, 0.0, 4.0)));
    }

    #[test]
    fn the_largest_cluster_is_counted_not_guessed() {
        assert_eq!(largest_cluster(&[1.0], 0.5), (1.0, 1.0));
        assert_eq!(
            largest_cluster(&[0.0, 1.0, 2.0, 10.0, 10.5], 1.0),
            (0.0, 2.0)
        );
        assert_eq!(
            largest_cluster(&[0.0, 5.0, 5.5, 6.0, 1e30], 1.0),
            (5.0, 6.0)
        );
        assert_eq!(largest_cluster(&[0.0, 1e30, 1e30, 2e30], 1.0), (1e30, 1e30));
    }

    #[test]
    fn the_warp_is_increasing_continuous_and_bounded() {
        let core = Core {
            centre: DVec3::new(1.0, 0.0, 0.0),
            spread: 2.0,
            half: 128.0,
        };
        let xs = [
            -3e38f32, -1e30, -1e3, -129.0, -127.0, -1.0, 0.0, 1.0, 3.0, 1e5, 3e38,
        ];
        let w: Vec<f32> = xs.iter().map(|&x| core.warp(x, 0, 1.0)).collect();
        assert!(w.windows(2).all(|p| p[0] < p[1]), "{w:?}");
        assert!(w.iter().all(|v| v.abs() < 64.0 * 90.0), "{w:?}");
        assert_eq!(core.warp(3.0, 0, 1.0), 1.0);
        // Continuous where the logarithm takes over (|d| = 64 spreads).
        let edge = 1.0 + 128.0;
        let (a, b) = (
            core.warp(edge - 1e-3, 0, 1.0),
            core.warp(edge + 1e-3, 0, 1.0),
        );
        assert!(
            (a - 64.0).abs() < 1e-3 && (b - 64.0).abs() < 1e-3,
            "{a} {b}"
        );
    }
}
