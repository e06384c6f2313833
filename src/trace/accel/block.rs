//! Four triangles in SoA, and the watertight test of [`super::triangle`] on all four at once:
//! the same operations in the same order lane by lane (so each lane's answer is the scalar
//! test's, bit for bit), on glam's `Vec4` (SSE2 on x86-64, NEON on aarch64).
//!
//! A block may hold the triangles of several leaves (a leaf is a run of its lanes), and lanes
//! that no leaf uses repeat the block's last triangle; every test takes the mask of the lanes
//! it asks about and reports only those, by lane. A block stores no primitive indices: the
//! tree numbers its triangles in block order (see [`super::wide::WideBvh::first_prim`]).

use glam::{BVec4A, Vec3A, Vec4};

use super::hit::Accept;
use super::triangle::{RayFrame, gamma};

/// `v[vertex][axis]` holds that coordinate of the four triangles.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(16))]
pub struct TriangleBlock {
    pub(super) v: [[Vec4; 3]; 3],
}

/// The closest hit in a block: the lane, its distance and barycentrics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlockHit {
    pub lane: u32,
    pub t: f32,
    pub b: [f32; 3],
}

impl TriangleBlock {
    /// One to four triangles; missing lanes repeat the last.
    pub fn new(tris: &[[Vec3A; 3]]) -> Self {
        assert!((1..=4).contains(&tris.len()));
        let lane = |i: usize| i.min(tris.len() - 1);
        let coord = |vertex: usize, axis: usize| {
            Vec4::from_array(std::array::from_fn(|i| tris[lane(i)][vertex][axis]))
        };
        Self {
            v: std::array::from_fn(|vertex| std::array::from_fn(|axis| coord(vertex, axis))),
        }
    }

    #[cfg(test)]
    fn triangle(&self, lane: usize) -> [Vec3A; 3] {
        std::array::from_fn(|vertex| {
            Vec3A::new(
                self.v[vertex][0][lane],
                self.v[vertex][1][lane],
                self.v[vertex][2][lane],
            )
        })
    }

    /// Lanes of `lanes` (a bit mask) that hit within `(0, t_max)`, their distances and edge
    /// functions. Most blocks a ray reaches are missed, so the test stops as soon as no lane
    /// is left: after the edge signs, then after the distance range, before the division and
    /// the error bound.
    #[inline(always)]
    fn test<const KZ: usize>(
        &self,
        ray: &RayFrame,
        t_max: f32,
        lanes: u32,
    ) -> Option<(u32, Vec4, [Vec4; 3], Vec4)> {
        let (kx, ky) = ((KZ + 1) % 3, (KZ + 2) % 3);
        let o = ray.origin;
        let (ox, oy, oz) = (Vec4::splat(o[kx]), Vec4::splat(o[ky]), Vec4::splat(o[KZ]));
        let (sx, sy) = (Vec4::splat(ray.sx), Vec4::splat(ray.sy));
        let mut x = [Vec4::ZERO; 3];
        let mut y = [Vec4::ZERO; 3];
        let mut z = [Vec4::ZERO; 3];
        for i in 0..3 {
            let zi = self.v[i][KZ] - oz;
            x[i] = (self.v[i][kx] - ox) + sx * zi;
            y[i] = (self.v[i][ky] - oy) + sy * zi;
            z[i] = zi;
        }
        let mut e = [
            x[1] * y[2] - y[1] * x[2],
            x[2] * y[0] - y[2] * x[0],
            x[0] * y[1] - y[0] * x[1],
        ];
        let zero = e[0].cmpeq(Vec4::ZERO) | e[1].cmpeq(Vec4::ZERO) | e[2].cmpeq(Vec4::ZERO);
        if zero.any() {
            // An edge function of exactly zero may be a rounding artefact: decide it in f64, as
            // the scalar test does, so that a ray through a shared edge hits exactly one side.
            let mut ea = e.map(|v| v.to_array());
            for lane in (0..4).filter(|&l| zero.bitmask() & (1 << l) != 0) {
                let p = |i: usize| (x[i][lane] as f64, y[i][lane] as f64);
                let ((x0, y0), (x1, y1), (x2, y2)) = (p(0), p(1), p(2));
                ea[0][lane] = (x1 * y2 - y1 * x2) as f32;
                ea[1][lane] = (x2 * y0 - y2 * x0) as f32;
                ea[2][lane] = (x0 * y1 - y0 * x1) as f32;
            }
            e = ea.map(Vec4::from_array);
        }
        let neg = e[0].cmplt(Vec4::ZERO) | e[1].cmplt(Vec4::ZERO) | e[2].cmplt(Vec4::ZERO);
        let pos = e[0].cmpgt(Vec4::ZERO) | e[1].cmpgt(Vec4::ZERO) | e[2].cmpgt(Vec4::ZERO);
        let det = e[0] + e[1] + e[2];
        let inside: BVec4A = !(neg & pos) & det.cmpne(Vec4::ZERO);
        if inside.bitmask() & lanes == 0 {
            return None;
        }
        let sz = Vec4::splat(ray.sz);
        let zs = z.map(|zi| zi * sz);
        let t_scaled = e[0] * zs[0] + e[1] * zs[1] + e[2] * zs[2];
        let tmax = Vec4::splat(t_max);
        let bound = tmax * det;
        let behind_neg =
            det.cmplt(Vec4::ZERO) & (t_scaled.cmpge(Vec4::ZERO) | t_scaled.cmplt(bound));
        let behind_pos =
            det.cmpgt(Vec4::ZERO) & (t_scaled.cmple(Vec4::ZERO) | t_scaled.cmpgt(bound));
        let in_range = inside & !behind_neg & !behind_pos;
        if in_range.bitmask() & lanes == 0 {
            return None;
        }
        let inv_det = Vec4::ONE / det;
        let t = t_scaled * inv_det;
        // Conservatively reject hits whose t is not provably positive (pbrt-v4 §6.8.4).
        let max_zt = zs[0].abs().max(zs[1].abs()).max(zs[2].abs());
        let delta_z = Vec4::splat(gamma(3)) * max_zt;
        let max_xt = x[0].abs().max(x[1].abs()).max(x[2].abs());
        let max_yt = y[0].abs().max(y[1].abs()).max(y[2].abs());
        let delta_x = Vec4::splat(gamma(5)) * (max_xt + max_zt);
        let delta_y = Vec4::splat(gamma(5)) * (max_yt + max_zt);
        let delta_e = Vec4::splat(2.0)
            * (Vec4::splat(gamma(2)) * max_xt * max_yt + delta_y * max_xt + delta_x * max_yt);
        let max_e = e[0].abs().max(e[1].abs()).max(e[2].abs());
        let delta_t = Vec4::splat(3.0)
            * (Vec4::splat(gamma(3)) * max_e * max_zt + delta_e * max_zt + delta_z * max_e)
            * inv_det.abs();
        // `t < t_max` and `t > delta_t` are false for NaN, so NaN lanes drop out here.
        let hit = (in_range & t.cmplt(tmax) & t.cmpgt(delta_t)).bitmask() & lanes;
        (hit != 0).then_some((hit, t, e, inv_det))
    }

    /// The closest of the triangles in `lanes` hit within `(0, t_max)`, the lowest lane of
    /// equal distances.
    #[inline(always)]
    pub fn closest<const KZ: usize>(
        &self,
        ray: &RayFrame,
        t_max: f32,
        lanes: u32,
    ) -> Option<BlockHit> {
        let (hit, t, e, inv_det) = self.test::<KZ>(ray, t_max, lanes)?;
        let lane = if hit & (hit - 1) == 0 {
            hit.trailing_zeros() as usize
        } else {
            let masked = Vec4::select(
                BVec4A::new(hit & 1 != 0, hit & 2 != 0, hit & 4 != 0, hit & 8 != 0),
                t,
                Vec4::INFINITY,
            );
            let nearest = masked.min_element();
            masked
                .cmpeq(Vec4::splat(nearest))
                .bitmask()
                .trailing_zeros() as usize
        };
        let inv = inv_det[lane];
        Some(BlockHit {
            lane: lane as u32,
            t: t[lane],
            b: [e[0][lane] * inv, e[1][lane] * inv, e[2][lane] * inv],
        })
    }

    /// True when any of the triangles in `lanes` is hit within `(0, t_max)`.
    #[inline(always)]
    pub fn any<const KZ: usize>(&self, ray: &RayFrame, t_max: f32, lanes: u32) -> bool {
        self.test::<KZ>(ray, t_max, lanes).is_some()
    }

    /// [`Self::closest`] among the hits that `accept` keeps (a cut-out's holes are not hits):
    /// the nearest accepted lane, the lowest of equal distances as there. Lane `l` is
    /// primitive `first_prim + l`.
    #[inline(always)]
    pub fn closest_accepted<const KZ: usize>(
        &self,
        ray: &RayFrame,
        t_max: f32,
        lanes: u32,
        first_prim: u32,
        accept: &impl Accept,
    ) -> Option<BlockHit> {
        let (mut hit, t, e, inv_det) = self.test::<KZ>(ray, t_max, lanes)?;
        let mut best: Option<BlockHit> = None;
        while hit != 0 {
            let lane = hit.trailing_zeros() as usize;
            hit &= hit - 1;
            if best.is_some_and(|b| t[lane] >= b.t) {
                continue;
            }
            let inv = inv_det[lane];
            let b = [e[0][lane] * inv, e[1][lane] * inv, e[2][lane] * inv];
            if accept.accepts(first_prim + lane as u32, b) {
                best = Some(BlockHit {
                    lane: lane as u32,
                    t: t[lane],
                    b,
                });
            }
        }
        best
    }

    /// [`Self::any`] among the hits that `accept` keeps.
    #[inline(always)]
    pub fn any_accepted<const KZ: usize>(
        &self,
        ray: &RayFrame,
        t_max: f32,
        lanes: u32,
        first_prim: u32,
        accept: &impl Accept,
    ) -> bool {
        let Some((mut hit, _, e, inv_det)) = self.test::<KZ>(ray, t_max, lanes) else {
            return false;
        };
        while hit != 0 {
            let lane = hit.trailing_zeros() as usize;
            hit &= hit - 1;
            let inv = inv_det[lane];
            if accept.accepts(
                first_prim + lane as u32,
                [e[0][lane] * inv, e[1][lane] * inv, e[2][lane] * inv],
            ) {
                return true;
            }
        }
        false
    }

    /// The scalar test on one lane (for tests).
    #[cfg(test)]
    fn scalar<const KZ: usize>(
        &self,
        ray: &RayFrame,
        lane: usize,
        t_max: f32,
    ) -> Option<super::triangle::TriangleHit> {
        use super::triangle::{intersect_k, to_lanes};
        intersect_k::<KZ>(ray, &to_lanes(&self.triangle(lane)), t_max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hash(mut x: u32) -> f32 {
        x ^= x >> 16;
        x = x.wrapping_mul(0x7feb_352d);
        x ^= x >> 15;
        x = x.wrapping_mul(0x846c_a68b);
        x ^= x >> 16;
        (x >> 8) as f32 / (1u32 << 24) as f32
    }

    fn v(seed: u32) -> Vec3A {
        Vec3A::new(
            hash(seed),
            hash(seed ^ 0x1234_5678),
            hash(seed ^ 0x0bad_f00d),
        ) * 2.0
            - 1.0
    }

    /// The block's answers for the lanes of `lanes` against the scalar test on each of them.
    fn check<const KZ: usize>(
        block: &TriangleBlock,
        ray: &RayFrame,
        lanes: u32,
        t_max: f32,
    ) -> bool {
        let best = (0..4)
            .filter(|l| lanes & (1 << l) != 0)
            .filter_map(|l| block.scalar::<KZ>(ray, l, t_max).map(|h| (l, h)))
            .min_by(|a, b| a.1.t.total_cmp(&b.1.t));
        let got = block.closest::<KZ>(ray, t_max, lanes);
        match (best, got) {
            (None, None) => {}
            (Some((l, h)), Some(g)) => {
                assert_eq!(g.t, h.t);
                assert_eq!(g.b, h.b);
                assert_eq!(block.triangle(l), block.triangle(g.lane as usize));
                assert!(lanes & (1 << g.lane) != 0, "{lanes:b}: lane {}", g.lane);
            }
            other => panic!("block and scalar disagree: {other:?}"),
        }
        assert_eq!(block.any::<KZ>(ray, t_max, lanes), best.is_some());
        best.is_some()
    }

    /// Every lane agrees with the scalar test bit for bit, for full and padded blocks, every run
    /// of lanes a leaf may ask about (and the lanes outside it are never reported), random rays
    /// of every dominant axis, and rays through shared vertices and edges.
    #[test]
    fn agrees_with_the_scalar_test_lane_by_lane() {
        let mut hits = 0;
        for i in 0..20_000u32 {
            let n = 1 + (i % 4) as usize;
            let mut tris: Vec<[Vec3A; 3]> = (0..n as u32)
                .map(|k| {
                    [
                        v(i * 97 + k * 3),
                        v(i * 97 + k * 3 + 1),
                        v(i * 97 + k * 3 + 2),
                    ]
                })
                .collect();
            if i % 5 == 0 && n > 1 {
                // A shared edge, hit exactly on it.
                tris[1][0] = tris[0][1];
                tris[1][1] = tris[0][2];
            }
            let block = TriangleBlock::new(&tris);
            // A run of lanes `first..first + len`, as a leaf sharing the block asks about.
            let first = (i / 4) % 4;
            let len = 1 + (i / 16) % (4 - first);
            let lanes = ((1 << len) - 1) << first;
            let o = v(i ^ 0xdead) * 3.0;
            let target = if i % 5 == 0 {
                (tris[0][1] + tris[0][2]) * 0.5
            } else {
                v(i ^ 0xbeef) * 0.5
            };
            let d = (target - o).normalize();
            let ray = RayFrame::new(o, d);
            let t_max = if i % 7 == 0 { 2.5 } else { f32::INFINITY };
            let hit = match ray.kz {
                0 => check::<0>(&block, &ray, lanes, t_max),
                1 => check::<1>(&block, &ray, lanes, t_max),
                _ => check::<2>(&block, &ray, lanes, t_max),
            };
            hits += usize::from(hit);
        }
        assert!(hits > 1000, "the rays should hit often: {hits}");
    }
}
