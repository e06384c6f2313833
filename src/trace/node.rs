//! The ray/node test of the traversal: all eight quantised child boxes of a CWBVH node at once.
//!
//! obvhs's own SSE test (`CwBvhNode::intersect_ray_simd`) converts the 48 child planes one byte
//! at a time and picks near and far planes with a branch per axis and node. Here the per-ray
//! work is done once ([`NodeRay`]): which of a node's min/max plane arrays is near on each axis
//! becomes a byte offset, so a node costs six 8-byte loads, widening unpacks and conversions in
//! SSE2 (the x86-64 baseline), and the hit mask is assembled only for the children that were hit.
//! The arithmetic (`q · (extent / d) + (p − o) / d`, then max/min in the same order, the same
//! `1e-4` floor on `t`) is obvhs's, so both give the same hit mask bit for bit; the unit test
//! checks that against obvhs on random nodes and rays.

use glam::Vec3A;
use obvhs::cwbvh::node::CwBvhNode;
use obvhs::ray::Ray;

/// obvhs's fixed lower bound on a child's entry distance (its `cwbvh::node::EPSILON`).
const NODE_T_MIN: f32 = 1e-4;

/// Byte offsets of the plane arrays inside a [`CwBvhNode`] (`repr(C)`, 80 bytes).
const MIN_X: usize = 32;
const PLANES: [usize; 3] = [MIN_X, MIN_X + 16, MIN_X + 32];

/// A ray prepared for node tests.
#[derive(Debug, Clone, Copy)]
pub struct NodeRay {
    origin: Vec3A,
    inv_dir: Vec3A,
    /// Per axis, the offset of the near and of the far plane array.
    near: [usize; 3],
    far: [usize; 3],
}

impl NodeRay {
    pub fn new(ray: &Ray) -> Self {
        let d = ray.direction;
        let mut near = PLANES;
        let mut far = PLANES.map(|p| p + 8);
        for (axis, neg) in [d.x < 0.0, d.y < 0.0, d.z < 0.0].into_iter().enumerate() {
            if neg {
                std::mem::swap(&mut near[axis], &mut far[axis]);
            }
        }
        Self {
            origin: ray.origin,
            inv_dir: ray.inv_direction,
            near,
            far,
        }
    }

    /// The node's hit mask, in obvhs's layout (internal children in the high byte, leaf
    /// primitives below), for children entered within `(1e-4, t_max]`.
    #[inline(always)]
    pub fn intersect(&self, node: &CwBvhNode, oct_inv4: u32, t_max: f32) -> u32 {
        let hits = self.child_hits(node, t_max);
        if hits == 0 {
            return 0;
        }
        let (child_bits8, bit_index8) = node.get_child_and_index_bits(oct_inv4);
        let mut mask = 0u32;
        let mut h = hits;
        while h != 0 {
            let shift = 8 * h.trailing_zeros();
            h &= h - 1;
            let bits = ((child_bits8 >> shift) & 0xff) as u32;
            let index = ((bit_index8 >> shift) & 0xff) as u32;
            mask |= bits << index;
        }
        mask
    }

    /// Bit `i` set when the ray enters child box `i`.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn child_hits(&self, node: &CwBvhNode, t_max: f32) -> u32 {
        use std::arch::x86_64::*;
        let scale = node.compute_extent() * self.inv_dir;
        let shift = (Vec3A::from(node.p) - self.origin) * self.inv_dir;
        let base = (node as *const CwBvhNode).cast::<u8>();
        // SAFETY: SSE2 is part of the x86-64 baseline; every offset is that of an 8-byte plane
        // array inside the 80-byte node, so each 8-byte load stays inside `*node`.
        unsafe {
            let zero = _mm_setzero_si128();
            let planes = |offset: usize| {
                let bytes = _mm_loadl_epi64(base.add(offset).cast::<__m128i>());
                let words = _mm_unpacklo_epi8(bytes, zero);
                (
                    _mm_cvtepi32_ps(_mm_unpacklo_epi16(words, zero)),
                    _mm_cvtepi32_ps(_mm_unpackhi_epi16(words, zero)),
                )
            };
            let slab = |axis: usize, s: f32, o: f32| {
                let (s, o) = (_mm_set1_ps(s), _mm_set1_ps(o));
                let (n0, n1) = planes(self.near[axis]);
                let (f0, f1) = planes(self.far[axis]);
                (
                    _mm_add_ps(_mm_mul_ps(n0, s), o),
                    _mm_add_ps(_mm_mul_ps(n1, s), o),
                    _mm_add_ps(_mm_mul_ps(f0, s), o),
                    _mm_add_ps(_mm_mul_ps(f1, s), o),
                )
            };
            let (xn0, xn1, xf0, xf1) = slab(0, scale.x, shift.x);
            let (yn0, yn1, yf0, yf1) = slab(1, scale.y, shift.y);
            let (zn0, zn1, zf0, zf1) = slab(2, scale.z, shift.z);
            let eps = _mm_set1_ps(NODE_T_MIN);
            let tmax = _mm_set1_ps(t_max);
            let enter0 = _mm_max_ps(_mm_max_ps(xn0, _mm_max_ps(yn0, zn0)), eps);
            let enter1 = _mm_max_ps(_mm_max_ps(xn1, _mm_max_ps(yn1, zn1)), eps);
            let exit0 = _mm_min_ps(_mm_min_ps(xf0, _mm_min_ps(yf0, zf0)), tmax);
            let exit1 = _mm_min_ps(_mm_min_ps(xf1, _mm_min_ps(yf1, zf1)), tmax);
            let lo = _mm_movemask_ps(_mm_cmple_ps(enter0, exit0)) as u32;
            let hi = _mm_movemask_ps(_mm_cmple_ps(enter1, exit1)) as u32;
            lo | (hi << 4)
        }
    }

    #[cfg(not(target_arch = "x86_64"))]
    #[inline(always)]
    fn child_hits(&self, node: &CwBvhNode, t_max: f32) -> u32 {
        let scale = node.compute_extent() * self.inv_dir;
        let shift = (Vec3A::from(node.p) - self.origin) * self.inv_dir;
        let bytes = bytemuck_bytes(node);
        let mut hits = 0;
        for child in 0..8 {
            let q = |offset: usize| bytes[offset + child] as f32;
            let n = Vec3A::new(q(self.near[0]), q(self.near[1]), q(self.near[2]));
            let f = Vec3A::new(q(self.far[0]), q(self.far[1]), q(self.far[2]));
            let enter = (n * scale + shift).max_element().max(NODE_T_MIN);
            let exit = (f * scale + shift).min_element().min(t_max);
            hits |= ((enter <= exit) as u32) << child;
        }
        hits
    }
}

#[cfg(not(target_arch = "x86_64"))]
fn bytemuck_bytes(node: &CwBvhNode) -> &[u8; 80] {
    // SAFETY: CwBvhNode is `repr(C)`, 80 bytes, plain old data.
    unsafe { &*(node as *const CwBvhNode).cast::<[u8; 80]>() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_offsets_match_the_node_layout() {
        let n = CwBvhNode::default();
        let base = &n as *const CwBvhNode as usize;
        assert_eq!(std::mem::size_of::<CwBvhNode>(), 80);
        assert_eq!(n.child_min_x.as_ptr() as usize - base, PLANES[0]);
        assert_eq!(n.child_max_x.as_ptr() as usize - base, PLANES[0] + 8);
        assert_eq!(n.child_min_y.as_ptr() as usize - base, PLANES[1]);
        assert_eq!(n.child_max_z.as_ptr() as usize - base, PLANES[2] + 8);
    }

    #[test]
    fn same_hit_masks_as_obvhs() {
        let mut state = 0x1234_5678u32;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            state
        };
        let mut unit = || (next() >> 8) as f32 / (1u32 << 24) as f32;
        let (mut partial, mut none) = (0, 0);
        for _ in 0..20_000 {
            let mut node = CwBvhNode {
                p: glam::Vec3::new(unit() - 0.5, unit() - 0.5, unit() - 0.5) * 4.0,
                e: [121, 122, 121],
                imask: 0,
                child_base_idx: 0,
                primitive_base_idx: 0,
                ..Default::default()
            };
            for c in 0..8 {
                // Mixed leaves (1-3 primitives at offsets) and internal children.
                node.child_meta[c] = if unit() < 0.5 {
                    (0b0010_0000 << (unit() * 3.0) as u32) as u8 | c as u8
                } else {
                    0b0010_0000 | (24 + c as u8)
                };
                let (a, b) = ((unit() * 255.0) as u8, (unit() * 255.0) as u8);
                let (c0, c1) = ((unit() * 255.0) as u8, (unit() * 255.0) as u8);
                let (d0, d1) = ((unit() * 255.0) as u8, (unit() * 255.0) as u8);
                node.child_min_x[c] = a.min(b);
                node.child_max_x[c] = a.max(b);
                node.child_min_y[c] = c0.min(c1);
                node.child_max_y[c] = c0.max(c1);
                node.child_min_z[c] = d0.min(d1);
                node.child_max_z[c] = d0.max(d1);
            }
            let o = Vec3A::new(unit() - 0.5, unit() - 0.5, unit() - 0.5) * 8.0;
            // Aimed near the node's centre (its boxes span about 4 units from `p`).
            let aim = Vec3A::from(node.p) + 2.0 + 3.0 * Vec3A::new(unit(), unit(), unit()) - 1.5;
            let d = (aim - o).normalize();
            let ray = Ray {
                origin: o,
                direction: d,
                inv_direction: d.recip(),
                tmin: 0.0,
                tmax: if unit() < 0.5 {
                    f32::INFINITY
                } else {
                    unit() * 5.0
                },
            };
            let oct = (if d.x < 0.0 { 0 } else { 0x0404_0404 })
                | (if d.y < 0.0 { 0 } else { 0x0202_0202 })
                | (if d.z < 0.0 { 0 } else { 0x0101_0101 });
            let ours = NodeRay::new(&ray).intersect(&node, oct, ray.tmax);
            assert_eq!(ours, node.intersect_ray(&ray, oct), "{node:?} {ray:?}");
            partial += (ours != 0 && NodeRay::new(&ray).child_hits(&node, ray.tmax) != 0xff) as u32;
            none += (ours == 0) as u32;
        }
        // The random nodes and rays must exercise hits, misses and partial masks.
        assert!(
            partial > 1000 && none > 1000,
            "{partial} partial, {none} empty"
        );
    }
}
