//! Ray packets: eight rays that share a dominant axis traced together, one ray per AVX lane
//! (Wald et al., "Interactive Rendering with Coherent Ray Tracing", 2001, on the 8-wide BVH of
//! [`super::wide`]). Coherent rays, such as a pixel's camera rays, visit nearly the same nodes
//! and triangles, so one node or triangle test serves eight rays, and the branches that a
//! single-ray traversal mispredicts are taken once per packet.
//!
//! Every lane computes exactly what the single-ray path computes for its ray: the slab test of
//! [`super::node`] (entry and exit as the min and max of the two planes' distances, which are
//! the near and far plane's) and the watertight test of [`super::triangle`], operation for
//! operation. So a packet finds the same closest distance as eight single rays; only between
//! triangles hit at exactly the same distance (a shared edge) may it name the other one.

use super::accel::Hit;
use super::block::TriangleBlock;
use super::simd8::{F8, M8};
use super::stack::{Entered, Entry, Stack};
use super::triangle::gamma;
use super::wide::{LEAF, WIDTH, WideBvh, leaf_blocks};

/// Eight rays in the BVH's frame, lane `i` of each array belonging to ray `i`; all share the
/// dominant axis `KZ` of their [`super::triangle::RayFrame`]s, whose shear is `shear`.
pub struct Packet {
    pub origin: [[f32; 8]; 3],
    pub inv_dir: [[f32; 8]; 3],
    /// `sx`, `sy`, `sz` of each ray's frame.
    pub shear: [[f32; 8]; 3],
    pub t_max: [f32; 8],
}

struct Lanes {
    o: [F8; 3],
    inv: [F8; 3],
    s: [F8; 3],
}

/// The closest hit of each ray of the packet within `(0, t_max)`.
///
/// # Safety
/// The CPU must support AVX.
#[target_feature(enable = "avx")]
pub unsafe fn closest<const KZ: usize>(bvh: &WideBvh, p: &Packet) -> [Option<Hit>; 8] {
    let r = Lanes {
        o: p.origin.map(|a| F8::from_array(a)),
        inv: p.inv_dir.map(|a| F8::from_array(a)),
        s: p.shear.map(|a| F8::from_array(a)),
    };
    let mut tmax = F8::from_array(p.t_max);
    let mut tmax_max = p.t_max.iter().fold(f32::NEG_INFINITY, |a, &b| a.max(b));
    let mut prim = [u32::MAX; 8];
    let mut bary = [[0.0f32; 3]; 8];
    let exit_scale = F8::splat(1.0 + 2.0 * gamma(3));
    let zero = F8::splat(0.0);
    let inf = F8::splat(f32::INFINITY);
    let mut stack = Stack::new();
    let mut current = 0u32;
    loop {
        if current & LEAF == 0 {
            let node = &bvh.nodes[current as usize];
            let mut entered = Entered::new();
            for c in 0..WIDTH {
                if node.planes[0][c] > node.planes[3][c] {
                    continue; // an empty slot
                }
                let slab = |axis: usize| {
                    let a = F8::splat(node.planes[axis][c])
                        .sub(r.o[axis])
                        .mul(r.inv[axis]);
                    let b = F8::splat(node.planes[3 + axis][c])
                        .sub(r.o[axis])
                        .mul(r.inv[axis]);
                    (a.min(b), a.max(b))
                };
                let (nx, fx) = slab(0);
                let (ny, fy) = slab(1);
                let (nz, fz) = slab(2);
                let t_in = nx.max(ny).max(nz.max(zero));
                let t_out = fx.min(fy).min(fz.min(tmax)).mul(exit_scale);
                let enters = t_in.le(t_out);
                if enters.bits() == 0 {
                    continue;
                }
                // The child's key: the nearest entry among the lanes that enter it.
                entered.insert(Entry {
                    child: node.child[c],
                    t: inf.blend(t_in, enters).min_lane(),
                });
            }
            if let Some(nearest) = entered.visit_nearest(&mut stack) {
                current = nearest;
                continue;
            }
        } else {
            let (first, count) = leaf_blocks(current);
            for block in &bvh.blocks[first..first + count] {
                for lane in 0..4 {
                    // Padding repeats the last triangle.
                    if lane > 0 && block.prim[lane] == block.prim[lane - 1] {
                        continue;
                    }
                    let Some((hit, t, e, inv_det)) = triangle::<KZ>(block, lane, &r, tmax) else {
                        continue;
                    };
                    tmax = tmax.blend(t, hit);
                    let (e, inv_det) = (e.map(|a| a.to_array()), inv_det.to_array());
                    let mut m = hit.bits();
                    while m != 0 {
                        let l = m.trailing_zeros() as usize;
                        m &= m - 1;
                        prim[l] = block.prim[lane];
                        bary[l] = [
                            e[0][l] * inv_det[l],
                            e[1][l] * inv_det[l],
                            e[2][l] * inv_det[l],
                        ];
                    }
                    tmax_max = tmax.max_lane();
                }
            }
        }
        let Some(child) = stack.pop_within(tmax_max) else {
            let t = tmax.to_array();
            return std::array::from_fn(|l| {
                (prim[l] != u32::MAX).then(|| Hit {
                    prim: prim[l],
                    t: t[l],
                    b: bary[l],
                })
            });
        };
        current = child;
    }
}

/// Triangle `lane` of `block` against the eight rays: the watertight test of
/// [`super::triangle::intersect_k`] lane by lane, in the same order of operations. Returns the
/// lanes that hit within `(0, tmax)`, their distances, edge functions and `1/det`.
#[inline]
#[target_feature(enable = "avx")]
fn triangle<const KZ: usize>(
    block: &TriangleBlock,
    lane: usize,
    r: &Lanes,
    tmax: F8,
) -> Option<(M8, F8, [F8; 3], F8)> {
    let (kx, ky) = ((KZ + 1) % 3, (KZ + 2) % 3);
    let v = |vertex: usize, axis: usize| F8::splat(block.v[vertex][axis][lane]);
    let zero = F8::splat(0.0);
    let mut x = [zero; 3];
    let mut y = [zero; 3];
    let mut z = [zero; 3];
    for i in 0..3 {
        let zi = v(i, KZ).sub(r.o[KZ]);
        x[i] = v(i, kx).sub(r.o[kx]).add(r.s[0].mul(zi));
        y[i] = v(i, ky).sub(r.o[ky]).add(r.s[1].mul(zi));
        z[i] = zi;
    }
    let mut e = [
        x[1].mul(y[2]).sub(y[1].mul(x[2])),
        x[2].mul(y[0]).sub(y[2].mul(x[0])),
        x[0].mul(y[1]).sub(y[0].mul(x[1])),
    ];
    let zero_edge = e[0].eq(zero).or(e[1].eq(zero)).or(e[2].eq(zero)).bits();
    if zero_edge != 0 {
        // Decide edge functions of exactly zero in f64, as the scalar test does.
        let (xa, ya) = (x.map(|a| a.to_array()), y.map(|a| a.to_array()));
        let mut ea = e.map(|a| a.to_array());
        for l in (0..8).filter(|&l| zero_edge & (1 << l) != 0) {
            let p = |i: usize| (xa[i][l] as f64, ya[i][l] as f64);
            let ((x0, y0), (x1, y1), (x2, y2)) = (p(0), p(1), p(2));
            ea[0][l] = (x1 * y2 - y1 * x2) as f32;
            ea[1][l] = (x2 * y0 - y2 * x0) as f32;
            ea[2][l] = (x0 * y1 - y0 * x1) as f32;
        }
        e = ea.map(|a| F8::from_array(a));
    }
    let neg = e[0].lt(zero).or(e[1].lt(zero)).or(e[2].lt(zero));
    let pos = e[0].gt(zero).or(e[1].gt(zero)).or(e[2].gt(zero));
    let det = e[0].add(e[1]).add(e[2]);
    let inside = det.ne(zero).and_not(neg.and(pos));
    if inside.bits() == 0 {
        return None;
    }
    let zs = z.map(|zi| zi.mul(r.s[2]));
    let t_scaled = e[0].mul(zs[0]).add(e[1].mul(zs[1])).add(e[2].mul(zs[2]));
    let bound = tmax.mul(det);
    let behind_neg = det.lt(zero).and(t_scaled.ge(zero).or(t_scaled.lt(bound)));
    let behind_pos = det.gt(zero).and(t_scaled.le(zero).or(t_scaled.gt(bound)));
    let in_range = inside.and_not(behind_neg).and_not(behind_pos);
    if in_range.bits() == 0 {
        return None;
    }
    let inv_det = F8::splat(1.0).div(det);
    let t = t_scaled.mul(inv_det);
    let max3 = |a: [F8; 3]| a[0].abs().max(a[1].abs()).max(a[2].abs());
    let max_zt = max3(zs);
    let delta_z = F8::splat(gamma(3)).mul(max_zt);
    let max_xt = max3(x);
    let max_yt = max3(y);
    let delta_x = F8::splat(gamma(5)).mul(max_xt.add(max_zt));
    let delta_y = F8::splat(gamma(5)).mul(max_yt.add(max_zt));
    let delta_e = F8::splat(2.0).mul(
        F8::splat(gamma(2))
            .mul(max_xt)
            .mul(max_yt)
            .add(delta_y.mul(max_xt))
            .add(delta_x.mul(max_yt)),
    );
    let max_e = max3(e);
    let delta_t = F8::splat(3.0)
        .mul(
            F8::splat(gamma(3))
                .mul(max_e)
                .mul(max_zt)
                .add(delta_e.mul(max_zt))
                .add(delta_z.mul(max_e)),
        )
        .mul(inv_det.abs());
    let hit = in_range.and(t.lt(tmax)).and(t.gt(delta_t));
    (hit.bits() != 0).then_some((hit, t, e, inv_det))
}
