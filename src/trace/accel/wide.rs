//! The CPU layout of the BVH: obvhs builds a binary tree (PLOC, reinsertion, SAH leaf collapse);
//! here it is collapsed into 8-wide nodes with full-precision child boxes in SoA, one array per
//! axis and side, so that a ray tests all eight children with a handful of SIMD operations
//! (the layout of Embree's BVH8), and leaves hold their triangles in blocks of four in SoA (see
//! [`super::block`]), tested together.
//!
//! obvhs's own wide form, the CWBVH, quantises child boxes to 8 bits, which suits GPUs whose
//! bandwidth is the limit; on a CPU the decoding costs more than the memory it saves, and
//! obvhs's conversion to it runs on one thread (70 % of a 1M-triangle build).

use glam::Vec3A;
use obvhs::bvh2::Bvh2;

use super::block::TriangleBlock;
use super::duplicates::Groups;
use super::huge_pages;

/// Trees above this size are traversed with prefetching (about a typical L2 cache).
const PREFETCH_ABOVE_BYTES: usize = 1 << 20;

/// Children per node.
pub const WIDTH: usize = 8;

/// A child reference: an inner node index, or (with [`LEAF`]) a run of triangle blocks.
pub const LEAF: u32 = 1 << 31;
const COUNT_SHIFT: u32 = 27;
const FIRST_MASK: u32 = (1 << COUNT_SHIFT) - 1;
/// Most blocks one leaf may hold (4 bits of count).
const MAX_LEAF_BLOCKS: usize = 16;

/// The blocks `first..first + count` of a leaf child reference.
#[inline(always)]
pub fn leaf_blocks(child: u32) -> (usize, usize) {
    let first = (child & FIRST_MASK) as usize;
    let count = (((child & !LEAF) >> COUNT_SHIFT) + 1) as usize;
    (first, count)
}

/// What an empty slot refers to: block 0 as a one-block leaf. No ray with a finite origin and a
/// finite, nonzero direction enters an empty slot, but the slab test's min and max drop NaNs, so
/// a NaN ray enters every slot; there it tests block 0 once more (a wasted test) instead of
/// walking back into the root, so every walk visits each inner node at most once and its stack
/// holds at most `7 · depth` entries whatever the ray.
pub const EMPTY_SLOT: u32 = LEAF;

/// Eight child boxes and references. Empty slots have the empty box (`lo = +∞`, `hi = −∞`),
/// which no finite ray enters, and refer to [`EMPTY_SLOT`].
#[derive(Debug, Clone, Copy)]
#[repr(C, align(32))]
pub struct WideNode {
    /// `planes[axis][child]` is the low side of the child's box on `axis`, `planes[3 + axis]`
    /// the high side.
    pub planes: [[f32; WIDTH]; 6],
    pub child: [u32; WIDTH],
}

impl WideNode {
    const EMPTY: Self = Self {
        planes: [
            [f32::INFINITY; WIDTH],
            [f32::INFINITY; WIDTH],
            [f32::INFINITY; WIDTH],
            [f32::NEG_INFINITY; WIDTH],
            [f32::NEG_INFINITY; WIDTH],
            [f32::NEG_INFINITY; WIDTH],
        ],
        child: [EMPTY_SLOT; WIDTH],
    };
}

/// The collapsed tree: node 0 is the root.
#[derive(Debug, Default)]
pub struct WideBvh {
    pub nodes: Vec<WideNode>,
    pub blocks: Vec<TriangleBlock>,
    /// Whether traversal should prefetch children: only for trees larger than the L2 cache.
    pub prefetch: bool,
}

impl WideBvh {
    /// Collapses `bvh2` (over `triangles`, already in the caller's frame, or over the boxes of
    /// `groups` of them). Returns the tree and the triangle order its blocks use: block
    /// triangle `i` is input triangle `order[i]`.
    pub fn from_bvh2(
        bvh2: &Bvh2,
        triangles: &[[Vec3A; 3]],
        groups: Option<&Groups>,
    ) -> (Self, Vec<u32>) {
        let mut out = Collapse {
            bvh2,
            triangles,
            groups,
            nodes: Vec::with_capacity(bvh2.nodes.len() / 4 + 1),
            blocks: Vec::with_capacity(triangles.len() / 3 + 1),
            order: Vec::with_capacity(triangles.len()),
        };
        if bvh2.nodes.is_empty() || triangles.is_empty() {
            return (Self::default(), Vec::new());
        }
        huge_pages::advise(&out.nodes);
        huge_pages::advise(&out.blocks);
        out.nodes.push(WideNode::EMPTY);
        let root = &bvh2.nodes[0];
        if root.is_leaf() {
            let child = out.leaf(0);
            set_child(
                &mut out.nodes[0],
                0,
                root.aabb().min,
                root.aabb().max,
                child,
            );
        } else {
            out.inner(0, 0);
        }
        let Collapse {
            nodes,
            blocks,
            order,
            ..
        } = out;
        let bytes =
            std::mem::size_of_val(nodes.as_slice()) + std::mem::size_of_val(blocks.as_slice());
        let prefetch = bytes > PREFETCH_ABOVE_BYTES;
        (
            Self {
                nodes,
                blocks,
                prefetch,
            },
            order,
        )
    }

    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of_val(self.nodes.as_slice()) + std::mem::size_of_val(self.blocks.as_slice())
    }
}

fn set_child(node: &mut WideNode, slot: usize, lo: Vec3A, hi: Vec3A, child: u32) {
    for axis in 0..3 {
        node.planes[axis][slot] = lo[axis];
        node.planes[3 + axis][slot] = hi[axis];
    }
    node.child[slot] = child;
}

struct Collapse<'a> {
    bvh2: &'a Bvh2,
    triangles: &'a [[Vec3A; 3]],
    groups: Option<&'a Groups>,
    nodes: Vec<WideNode>,
    blocks: Vec<TriangleBlock>,
    order: Vec<u32>,
}

impl Collapse<'_> {
    /// Fills wide node `at` with the up-to-eight descendants of inner bvh2 node `id` found by
    /// repeatedly opening the inner child of largest surface area (the usual greedy collapse).
    fn inner(&mut self, at: usize, id: usize) {
        let nodes = &self.bvh2.nodes;
        let first = nodes[id].first_index as usize;
        let mut kids: Vec<usize> = vec![first, first + 1];
        while kids.len() < WIDTH {
            let widest = kids
                .iter()
                .enumerate()
                .filter(|(_, k)| !nodes[**k].is_leaf())
                .max_by(|a, b| {
                    let (sa, sb) = (
                        nodes[*a.1].aabb().half_area(),
                        nodes[*b.1].aabb().half_area(),
                    );
                    sa.total_cmp(&sb)
                });
            let Some((slot, &open)) = widest else { break };
            let f = nodes[open].first_index as usize;
            kids[slot] = f;
            kids.push(f + 1);
        }
        for (slot, &k) in kids.iter().enumerate() {
            let aabb = *nodes[k].aabb();
            let child = if nodes[k].is_leaf() {
                self.leaf(k)
            } else {
                let index = self.nodes.len();
                self.nodes.push(WideNode::EMPTY);
                self.inner(index, k);
                index as u32
            };
            set_child(&mut self.nodes[at], slot, aabb.min, aabb.max, child);
        }
    }

    /// Lays out the triangles of bvh2 leaf `id` in blocks and returns the child reference.
    fn leaf(&mut self, id: usize) -> u32 {
        let bvh2 = self.bvh2;
        let node = &bvh2.nodes[id];
        let first = node.first_index as usize;
        let prims = &bvh2.primitive_indices[first..first + node.prim_count as usize];
        match self.groups {
            None => self.blocks_or_subtree(prims, *node.aabb()),
            Some(g) => {
                let tris: Vec<u32> = prims.iter().flat_map(|&p| g.members(p)).copied().collect();
                self.blocks_or_subtree(&tris, *node.aabb())
            }
        }
    }

    /// A leaf of `tris` (all inside `aabb`), or, for more than a leaf holds (only a group of
    /// identical boxes gets there), an 8-wide subtree of such leaves with that same box.
    fn blocks_or_subtree(&mut self, tris: &[u32], aabb: obvhs::aabb::Aabb) -> u32 {
        if tris.len() <= 4 * MAX_LEAF_BLOCKS {
            return self.blocks(tris);
        }
        let index = self.nodes.len();
        self.nodes.push(WideNode::EMPTY);
        let per_child = tris.len().div_ceil(WIDTH);
        for (slot, chunk) in tris.chunks(per_child).enumerate() {
            let child = self.blocks_or_subtree(chunk, aabb);
            set_child(&mut self.nodes[index], slot, aabb.min, aabb.max, child);
        }
        index as u32
    }

    /// Lays out `tris` (at most `4 · MAX_LEAF_BLOCKS`) in blocks; returns the leaf reference.
    fn blocks(&mut self, tris: &[u32]) -> u32 {
        let first_block = self.blocks.len();
        for chunk in tris.chunks(4) {
            let base = self.order.len() as u32;
            let ids: [u32; 4] = std::array::from_fn(|i| base + i as u32);
            let mut lanes = [[Vec3A::ZERO; 3]; 4];
            for (lane, &p) in lanes.iter_mut().zip(chunk) {
                *lane = self.triangles[p as usize];
            }
            self.order.extend_from_slice(chunk);
            let n = chunk.len();
            self.blocks.push(TriangleBlock::new(&lanes[..n], &ids[..n]));
        }
        let count = self.blocks.len() - first_block;
        debug_assert!((1..=MAX_LEAF_BLOCKS).contains(&count));
        assert!(
            first_block <= FIRST_MASK as usize,
            "BVH: more than 2^27 triangle blocks"
        );
        LEAF | (((count - 1) as u32) << COUNT_SHIFT) | first_block as u32
    }
}
