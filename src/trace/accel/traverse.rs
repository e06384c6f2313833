//! The single-ray traversals of [`super::Accel`]: closest hit (children visited near to
//! far, culled by the best distance so far) and occlusion (stops at the first hit), each
//! generated with the AVX and with the portable node test of [`super::node`], and each for the
//! hits that an [`Accept`] keeps (every hit, or a cut-out's).

use super::hit::{Accept, Hit};
use super::node::NodeRay;
use super::stack::{Entered, Entry, Stack};
use super::triangle::RayFrame;
use super::wide::{LEAF, WIDTH, WideBvh, leaf_lanes};

/// Asks the CPU to start loading a child's node or block: in a large BVH most of a ray's
/// time is spent waiting for memory, and the other children are visited after this one. (A BVH
/// that fits in the caches gains nothing: [`WideBvh::prefetch`] is off for those.)
#[inline(always)]
fn prefetch(bvh: &WideBvh, child: u32) {
    #[cfg(target_arch = "x86_64")]
    if bvh.prefetch {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        // A node (224 bytes at 0 or 32 past a cache line) spans four lines, its child
        // references in the last; a block (144 bytes) three.
        let (p, lines) = if child & LEAF == 0 {
            let p = bvh.nodes.as_ptr().wrapping_add(child as usize).cast::<i8>();
            (p, 4)
        } else {
            let p = bvh.blocks.as_ptr().wrapping_add(leaf_lanes(child).0);
            (p.cast::<i8>(), 3)
        };
        for line in 0..lines {
            // SAFETY: a prefetch is a hint that never faults, whatever the address; the
            // pointer is not dereferenced.
            unsafe { _mm_prefetch::<_MM_HINT_T0>(p.wrapping_add(64 * line)) };
        }
    }
}

/// The closest-hit and occlusion traversals, generated twice: once with the AVX node test
/// inside an AVX function (so that every SIMD operation, the triangle blocks' too, is
/// VEX-encoded and inlined), once with the portable one.
macro_rules! traversals {
    ($closest:ident, $any:ident, $hits:ident $(, #[$feature:meta])?) => {
        $(#[$feature])?
        pub(super) fn $closest<const KZ: usize, A: Accept>(
            bvh: &WideBvh,
            node_ray: &NodeRay,
            frame: &RayFrame,
            mut t_max: f32,
            accept: &A,
        ) -> Option<Hit> {
            let mut best: Option<Hit> = None;
            let mut stack = Stack::new();
            let mut current = 0u32;
            let mut enter = [0.0f32; WIDTH];
            loop {
                if current & LEAF == 0 {
                    let node = &bvh.nodes[current as usize];
                    #[allow(unused_unsafe)]
                    // SAFETY: the AVX form is only generated inside an AVX function.
                    let mut mask = unsafe { node_ray.$hits(node, t_max, &mut enter) };
                    if mask != 0 {
                        let first = mask.trailing_zeros() as usize;
                        mask &= mask - 1;
                        if mask == 0 {
                            current = node.child[first];
                            continue;
                        }
                        // Several children: visit the nearest now, push the others far to near.
                        let mut entered = Entered::new();
                        entered.insert(Entry { child: node.child[first], t: enter[first] });
                        prefetch(bvh, node.child[first]);
                        while mask != 0 {
                            let c = mask.trailing_zeros() as usize;
                            mask &= mask - 1;
                            prefetch(bvh, node.child[c]);
                            entered.insert(Entry { child: node.child[c], t: enter[c] });
                        }
                        if let Some(nearest) = entered.visit_nearest(&mut stack) {
                            current = nearest;
                            continue;
                        }
                    }
                } else {
                    let (index, lanes) = leaf_lanes(current);
                    let block = &bvh.blocks[index];
                    let found = if A::ALL {
                        block.closest::<KZ>(frame, t_max, lanes)
                    } else {
                        let first = bvh.first_prim[index];
                        block.closest_accepted::<KZ>(frame, t_max, lanes, first, accept)
                    };
                    if let Some(h) = found {
                        t_max = h.t;
                        // The block's number is looked up once, at the end.
                        best = Some(Hit { prim: index as u32 * 4 + h.lane, t: h.t, b: h.b });
                    }
                }
                match stack.pop_within(t_max) {
                    None => {
                        return best.map(|h| {
                            let (index, lane) = (h.prim as usize / 4, h.prim % 4);
                            Hit { prim: bvh.first_prim[index] + lane, ..h }
                        });
                    }
                    Some(child) => current = child,
                }
            }
        }

        $(#[$feature])?
        pub(super) fn $any<const KZ: usize, A: Accept>(
            bvh: &WideBvh,
            node_ray: &NodeRay,
            frame: &RayFrame,
            t_max: f32,
            accept: &A,
        ) -> bool {
            let mut stack = Stack::new();
            let mut current = 0u32;
            let mut enter = [0.0f32; WIDTH];
            loop {
                if current & LEAF == 0 {
                    let node = &bvh.nodes[current as usize];
                    #[allow(unused_unsafe)]
                    // SAFETY: the AVX form is only generated inside an AVX function.
                    let mut mask = unsafe { node_ray.$hits(node, t_max, &mut enter) };
                    if mask != 0 {
                        let first = mask.trailing_zeros() as usize;
                        mask &= mask - 1;
                        while mask != 0 {
                            let c = mask.trailing_zeros() as usize;
                            mask &= mask - 1;
                            prefetch(bvh, node.child[c]);
                            stack.push(Entry { child: node.child[c], t: 0.0 });
                        }
                        current = node.child[first];
                        continue;
                    }
                } else {
                    let (index, lanes) = leaf_lanes(current);
                    let block = &bvh.blocks[index];
                    let found = if A::ALL {
                        block.any::<KZ>(frame, t_max, lanes)
                    } else {
                        let first = bvh.first_prim[index];
                        block.any_accepted::<KZ>(frame, t_max, lanes, first, accept)
                    };
                    if found {
                        return true;
                    }
                }
                match stack.pop() {
                    None => return false,
                    Some(e) => current = e.child,
                }
            }
        }
    };
}

traversals!(closest_portable, any_portable, hits_portable);
#[cfg(target_arch = "x86_64")]
traversals!(closest_avx, any_avx, hits_avx, #[target_feature(enable = "avx")]);
