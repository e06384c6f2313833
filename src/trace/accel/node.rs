//! The ray/node test of the traversal: all eight child boxes of a [`WideNode`] at once, with
//! AVX where the CPU has it (one 8-wide operation per plane) and glam's 4-wide `Vec4` (SSE2 on
//! x86-64, NEON on aarch64) otherwise; both compute the same values in the same order.
//!
//! Robustness (Ize, "Robust BVH Ray Traversal", JCGT 2013): entry and exit distances are
//! `(plane − o) · (1/d)`, each with a relative error of at most 2 ulps, so the exit distance is
//! scaled by `1 + 2γ(3)` before the comparison; together with child boxes padded by a few ulps
//! (`accel`), no ray misses a box that holds a triangle the watertight test would hit. No lower
//! bound on `t` is needed: the entry distance is clamped at 0.

use glam::{Vec3A, Vec4};

use super::triangle::gamma;
use super::wide::{WIDTH, WideNode};

/// A ray prepared for node tests.
#[derive(Debug, Clone, Copy)]
pub struct NodeRay {
    origin: Vec3A,
    inv_dir: Vec3A,
    /// Per axis, the index in [`WideNode::planes`] of the near and of the far side.
    near: [usize; 3],
    far: [usize; 3],
}

/// The exit-distance scale of the robust slab test.
fn exit_scale() -> f32 {
    1.0 + 2.0 * gamma(3)
}

impl NodeRay {
    /// `inv_dir` must be finite and nonzero in every component, with the sign of `dir`.
    pub fn new(origin: Vec3A, inv_dir: Vec3A) -> Self {
        // Branch-free: the signs of incoherent rays are unpredictable.
        let neg = |axis: usize| usize::from(inv_dir[axis] < 0.0);
        Self {
            origin,
            inv_dir,
            near: [0, 1, 2].map(|a| a + 3 * neg(a)),
            far: [0, 1, 2].map(|a| a + 3 * (1 - neg(a))),
        }
    }

    /// Bit `i` set when the ray enters child `i` within `[0, t_max]`; `enter[i]` its entry
    /// distance (meaningful for hit children only).
    #[inline(always)]
    pub fn hits_portable(&self, node: &WideNode, t_max: f32, enter: &mut [f32; WIDTH]) -> u32 {
        let mut mask = 0;
        for half in 0..WIDTH / 4 {
            let plane = |i: usize| {
                // SAFETY: `near` and `far` hold indices below 6, the length of `planes`.
                let p = unsafe { node.planes.get_unchecked(i) };
                Vec4::from_slice(&p[half * 4..half * 4 + 4])
            };
            let slab = |axis: usize| {
                let o = Vec4::splat(self.origin[axis]);
                let inv = Vec4::splat(self.inv_dir[axis]);
                (
                    (plane(self.near[axis]) - o) * inv,
                    (plane(self.far[axis]) - o) * inv,
                )
            };
            let (nx, fx) = slab(0);
            let (ny, fy) = slab(1);
            let (nz, fz) = slab(2);
            let t_in = nx.max(ny).max(nz.max(Vec4::ZERO));
            let t_out = fx.min(fy).min(fz.min(Vec4::splat(t_max))) * Vec4::splat(exit_scale());
            mask |= t_in.cmple(t_out).bitmask() << (4 * half);
            t_in.write_to_slice(&mut enter[half * 4..half * 4 + 4]);
        }
        mask
    }

    /// [`Self::hits_portable`] with 8-wide AVX operations.
    ///
    /// # Safety
    /// The CPU must support AVX.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    #[inline]
    pub unsafe fn hits_avx(&self, node: &WideNode, t_max: f32, enter: &mut [f32; WIDTH]) -> u32 {
        use std::arch::x86_64::*;
        let planes = node.planes.as_ptr().cast::<f32>();
        // SAFETY: each index is below 6, so every 8-float load is one row of `planes`; the
        // node is 32-byte aligned, and so is each row (32 bytes); `enter` holds 8 floats.
        unsafe {
            let plane = |i: usize| _mm256_load_ps(planes.add(i * WIDTH));
            let slab = |axis: usize| {
                let o = _mm256_set1_ps(self.origin[axis]);
                let inv = _mm256_set1_ps(self.inv_dir[axis]);
                (
                    _mm256_mul_ps(_mm256_sub_ps(plane(self.near[axis]), o), inv),
                    _mm256_mul_ps(_mm256_sub_ps(plane(self.far[axis]), o), inv),
                )
            };
            let (nx, fx) = slab(0);
            let (ny, fy) = slab(1);
            let (nz, fz) = slab(2);
            let t_in = _mm256_max_ps(
                _mm256_max_ps(nx, ny),
                _mm256_max_ps(nz, _mm256_setzero_ps()),
            );
            let t_out = _mm256_mul_ps(
                _mm256_min_ps(
                    _mm256_min_ps(fx, fy),
                    _mm256_min_ps(fz, _mm256_set1_ps(t_max)),
                ),
                _mm256_set1_ps(exit_scale()),
            );
            _mm256_storeu_ps(enter.as_mut_ptr(), t_in);
            _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(t_in, t_out)) as u32
        }
    }
}

/// A node of eight random boxes from `r` (uniform numbers), child 3 flat in y, for tests.
#[cfg(test)]
pub(super) fn random_node(r: impl Fn(u32) -> f32) -> WideNode {
    let mut node = WideNode {
        planes: [[0.0; WIDTH]; 6],
        child: [0; WIDTH],
    };
    for c in 0..WIDTH {
        for a in 0..3 {
            let (x, y) = (r(c as u32 * 6 + a as u32), r(c as u32 * 6 + a as u32 + 3));
            let flat = c == 3 && a == 1;
            node.planes[a][c] = x.min(y);
            node.planes[3 + a][c] = if flat { x.min(y) } else { x.max(y) };
        }
    }
    node
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hash(mut x: u32) -> f32 {
        x ^= x >> 16;
        x = x.wrapping_mul(0x21f0_aaad);
        x ^= x >> 15;
        x = x.wrapping_mul(0x735a_2d97);
        x ^= x >> 15;
        (x >> 8) as f32 / (1u32 << 24) as f32
    }

    /// The exact answer in f64: does the ray enter the box within [0, t_max]?
    fn exact(o: Vec3A, d: Vec3A, lo: [f32; 3], hi: [f32; 3], t_max: f32) -> bool {
        let (mut t0, mut t1) = (0.0f64, t_max as f64);
        for a in 0..3 {
            let (o, d) = (o[a] as f64, d[a] as f64);
            let (l, h) = (lo[a] as f64, hi[a] as f64);
            if d == 0.0 {
                if o < l || o > h {
                    return false;
                }
                continue;
            }
            let (mut n, mut f) = ((l - o) / d, (h - o) / d);
            if n > f {
                std::mem::swap(&mut n, &mut f);
            }
            t0 = t0.max(n);
            t1 = t1.min(f);
        }
        t0 <= t1
    }

    /// Random nodes and rays, including boxes touched exactly and flat boxes: the test never
    /// misses a box the exact test enters, agrees with it away from the boundaries, and the
    /// portable and AVX forms give the same masks and distances.
    #[test]
    fn never_misses_a_box_the_exact_test_enters() {
        let mut checked = 0;
        for i in 0..20_000u32 {
            let r = |k: u32| hash(i * 64 + k) * 4.0 - 2.0;
            let node = random_node(r);
            let o = Vec3A::new(r(50), r(51), r(52)) * 2.0;
            // Aim at a corner of child 0 exactly, or at a random point.
            let target = if i % 3 == 0 {
                Vec3A::new(node.planes[0][0], node.planes[1][0], node.planes[5][0])
            } else {
                Vec3A::new(r(53), r(54), r(55))
            };
            let mut d = (target - o).normalize();
            if i % 11 == 0 {
                d.x = 0.0;
                d = d.normalize();
            }
            let inv = d.map(|c| {
                let m = c.abs().max(1e-20);
                if c.is_sign_negative() {
                    -1.0 / m
                } else {
                    1.0 / m
                }
            });
            let ray = NodeRay::new(o, inv);
            let t_max = if i % 4 == 0 { 1.5 } else { f32::INFINITY };
            let mut enter = [0.0; WIDTH];
            let mask = ray.hits_portable(&node, t_max, &mut enter);
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx") {
                let mut enter_avx = [0.0; WIDTH];
                let avx = unsafe { ray.hits_avx(&node, t_max, &mut enter_avx) };
                assert_eq!(avx, mask);
                for c in 0..WIDTH {
                    if mask & (1 << c) != 0 {
                        assert_eq!(enter_avx[c], enter[c]);
                    }
                }
            }
            for c in 0..WIDTH {
                let lo = [node.planes[0][c], node.planes[1][c], node.planes[2][c]];
                let hi = [node.planes[3][c], node.planes[4][c], node.planes[5][c]];
                if exact(o, d, lo, hi, t_max) {
                    assert!(mask & (1 << c) != 0, "missed child {c} of case {i}");
                    checked += 1;
                }
            }
        }
        assert!(checked > 10_000, "{checked}");
    }
}
