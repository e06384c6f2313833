//! The node test of a ray packet ([`super::packet`]): one test of the packet's bounds against
//! all eight child boxes at once (the lanes are the children), instead of one test of the
//! eight rays (the lanes) per child. A child is entered when some ray of the packet may enter
//! it, and a ray that a child's box does not hold simply misses its triangles there, so the
//! answers are those of testing each ray (Reshetov et al., "Multi-Level Ray Tracing
//! Algorithm", 2005; Embree's coherent packets work the same way).
//!
//! The bounds are exact bounds of what each lane's slab test computes, not approximations of
//! the rays: a lane's distance to a plane is `fl(fl(plane − o)·inv)` (as in
//! [`super::node`]), which rounding keeps monotone in `o` and, for a fixed sign of the other
//! factor, in `inv`; so over the packet's least and greatest `o` and `inv` on an axis, the
//! least and greatest of the four corner products bound every lane's value, rounded the same
//! way. With those, the bound on the entry distance is at most each lane's, and the bound on
//! the exit distance at least each lane's: no child that a lane's own test enters is culled.

use super::triangle::gamma;
use super::wide::WideNode;
use crate::trace::simd::F8;

/// The least and greatest origin and inverse direction of the packet's rays, per axis.
pub struct Frustum {
    o: [(F8, F8); 3],
    inv: [(F8, F8); 3],
}

impl Frustum {
    /// The bounds of lanes `o` and `inv` (the rays' origins and inverse directions in the BVH
    /// frame).
    #[inline]
    #[target_feature(enable = "avx")]
    pub fn of(o: &[F8; 3], inv: &[F8; 3]) -> Self {
        let bounds = |v: &F8| (F8::splat(v.min_lane()), F8::splat(v.max_lane()));
        Self {
            o: [0, 1, 2].map(|a| bounds(&o[a])),
            inv: [0, 1, 2].map(|a| bounds(&inv[a])),
        }
    }

    /// Bit `c` set for the children of `node` that some ray may enter within `[0, t_max]`
    /// (`t_max` the largest of the rays' limits), and the least distance at which any may
    /// enter each (meaningful for those children only). Empty slots are never entered.
    #[inline]
    #[target_feature(enable = "avx")]
    pub fn enters(&self, node: &WideNode, t_max: f32) -> (u32, F8) {
        let plane = |i: usize| F8::from_array(node.planes[i]);
        // The least and greatest of a lane's distance to `plane` on `axis`.
        let distances = |plane: F8, axis: usize| {
            let (o_lo, o_hi) = self.o[axis];
            let (inv_lo, inv_hi) = self.inv[axis];
            let (d_lo, d_hi) = (plane.sub(o_hi), plane.sub(o_lo));
            let p = [
                d_lo.mul(inv_lo),
                d_lo.mul(inv_hi),
                d_hi.mul(inv_lo),
                d_hi.mul(inv_hi),
            ];
            (
                p[0].min(p[1]).min(p[2].min(p[3])),
                p[0].max(p[1]).max(p[2].max(p[3])),
            )
        };
        // A lane's entry on an axis is the lesser of its two planes' distances, its exit the
        // greater (as in the packet's per-ray test, whatever the direction's sign).
        let slab = |axis: usize| {
            let (lo_least, lo_most) = distances(plane(axis), axis);
            let (hi_least, hi_most) = distances(plane(3 + axis), axis);
            (lo_least.min(hi_least), lo_most.max(hi_most))
        };
        let (nx, fx) = slab(0);
        let (ny, fy) = slab(1);
        let (nz, fz) = slab(2);
        let t_in = nx.max(ny).max(nz.max(F8::splat(0.0)));
        let t_out = fx
            .min(fy)
            .min(fz.min(F8::splat(t_max)))
            .mul(F8::splat(1.0 + 2.0 * gamma(3)));
        // An empty slot (`lo = +∞`, `hi = −∞`) has an infinite slab on every axis.
        let filled = plane(0).le(plane(3));
        (t_in.le(t_out).and(filled).bits(), t_in)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trace::accel::node::random_node;
    use crate::trace::accel::wide::WIDTH;

    /// A uniform number in [0, 1) from the sampler's integer hash.
    fn hash(x: u32) -> f32 {
        (crate::trace::sampler::hash(x) >> 8) as f32 / (1u32 << 24) as f32
    }

    /// One lane's slab test of child `c`, as the packet's per-ray test computes it.
    fn lane_enters(node: &WideNode, c: usize, o: [f32; 3], inv: [f32; 3], t_max: f32) -> bool {
        let mut t_in = 0.0f32;
        let mut t_out = t_max;
        for a in 0..3 {
            let p = (node.planes[a][c] - o[a]) * inv[a];
            let q = (node.planes[3 + a][c] - o[a]) * inv[a];
            t_in = t_in.max(p.min(q));
            t_out = t_out.min(p.max(q));
        }
        node.planes[0][c] <= node.planes[3][c] && t_in <= t_out * (1.0 + 2.0 * gamma(3))
    }

    /// Random nodes (some slots empty, some boxes flat) and packets (one origin or eight,
    /// narrow or wide, directions of mixed signs, rays aimed at box corners): every child that
    /// some lane's own test enters is entered, at a distance no greater than that lane's, and
    /// narrow packets enter few children that no lane enters.
    #[test]
    fn enters_every_child_a_lane_enters() {
        if !std::arch::is_x86_feature_detected!("avx") {
            eprintln!("skipped: the CPU lacks AVX");
            return;
        }
        let (mut entered, mut extra, mut needed) = (0, 0, 0);
        for i in 0..4000u32 {
            let r = |k: u32| hash(i * 1024 + k) * 4.0 - 2.0;
            let mut node = random_node(r);
            for c in 0..WIDTH {
                if (i + c as u32).is_multiple_of(7) {
                    for a in 0..3 {
                        node.planes[a][c] = f32::INFINITY;
                        node.planes[3 + a][c] = f32::NEG_INFINITY;
                    }
                }
            }
            let eye = [r(100), r(101), r(102)].map(|x| x * 3.0);
            let spread = if i % 3 == 0 { 1.0 } else { 0.02 };
            let aim = [r(103), r(104), r(105)];
            let (mut o, mut inv) = ([[0.0f32; 8]; 3], [[0.0f32; 8]; 3]);
            for l in 0..8 {
                let k = 200 + l as u32 * 8;
                let origin = if i % 4 == 0 {
                    [0, 1, 2].map(|a| eye[a] + r(k + a as u32) * 0.1)
                } else {
                    eye
                };
                let target = if i % 5 == 0 && l == 2 {
                    [node.planes[0][1], node.planes[4][1], node.planes[2][1]]
                } else {
                    [0, 1, 2].map(|a| aim[a] + r(k + 3 + a as u32) * spread)
                };
                let d = [0, 1, 2].map(|a| target[a] - origin[a]);
                for a in 0..3 {
                    o[a][l] = origin[a];
                    let m = d[a].abs().max(1e-20);
                    inv[a][l] = if d[a].is_sign_negative() {
                        -1.0 / m
                    } else {
                        1.0 / m
                    };
                }
            }
            let t_max = if i % 2 == 0 { 1.5 } else { f32::INFINITY };
            // SAFETY: AVX is present.
            let (mask, t_in) = unsafe {
                let f = Frustum::of(
                    &o.map(|a| F8::from_array(a)),
                    &inv.map(|a| F8::from_array(a)),
                );
                let (mask, t) = f.enters(&node, t_max);
                (mask, t.to_array())
            };
            for (c, &t_in) in t_in.iter().enumerate() {
                let mut any = false;
                for l in 0..8 {
                    let lo = [0, 1, 2].map(|a| o[a][l]);
                    let li = [0, 1, 2].map(|a| inv[a][l]);
                    if lane_enters(&node, c, lo, li, t_max) {
                        any = true;
                        assert!(mask & (1 << c) != 0, "case {i}: lane {l} enters child {c}");
                        let own = (0..3)
                            .map(|a| {
                                let p = (node.planes[a][c] - lo[a]) * li[a];
                                let q = (node.planes[3 + a][c] - lo[a]) * li[a];
                                p.min(q)
                            })
                            .fold(0.0f32, f32::max);
                        assert!(t_in <= own, "case {i}: child {c} at {t_in} > {own}");
                    }
                }
                needed += usize::from(any);
                entered += usize::from(mask & (1 << c) != 0);
                extra += usize::from(mask & (1 << c) != 0 && !any && spread < 0.5 && i % 4 != 0);
            }
        }
        assert!(needed > 3000, "{needed}");
        // Narrow packets from one origin: the bounds are tight.
        assert!(
            extra * 10 < needed,
            "{extra} extra of {entered} entered, {needed} needed"
        );
    }
}
