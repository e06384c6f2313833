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
use obvhs::{aabb::Aabb, bvh2::Bvh2};
use rayon::prelude::*;

use super::block::TriangleBlock;
use super::duplicates::Groups;
use super::huge_pages;

/// Trees above this size are traversed with prefetching (about a typical L2 cache).
const PREFETCH_ABOVE_BYTES: usize = 1 << 20;

/// Children per node.
pub const WIDTH: usize = 8;

/// A child reference: an inner node index, or (with [`LEAF`]) a leaf: a run of lanes of one
/// triangle block.
pub const LEAF: u32 = 1 << 31;
const LANES_SHIFT: u32 = 27;
const BLOCK_MASK: u32 = (1 << LANES_SHIFT) - 1;

/// The block and the mask of its lanes that a leaf child reference holds.
#[inline(always)]
pub fn leaf_lanes(child: u32) -> (usize, u32) {
    (
        (child & BLOCK_MASK) as usize,
        (child & !LEAF) >> LANES_SHIFT,
    )
}

/// What an empty slot refers to: no lanes of block 0. No ray with a finite origin and a finite,
/// nonzero direction enters an empty slot, but the slab test's min and max drop NaNs, so a NaN
/// ray enters every slot; there it tests nothing instead of walking back into the root, so
/// every walk visits each inner node at most once and its stack holds at most `7 · depth`
/// entries whatever the ray.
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
///
/// Leaves hold at most four triangles, and leaves near each other in the tree share blocks
/// where they fit (a leaf of three and one of one fill a block), so that few lanes are left
/// empty. The triangles are numbered in block order, skipping empty lanes: lane `l` of block
/// `k` is triangle `first_prim[k] + l`, so no block stores indices.
#[derive(Debug, Default)]
pub struct WideBvh {
    pub nodes: Vec<WideNode>,
    pub blocks: Vec<TriangleBlock>,
    /// Per block, the number of its lane 0 in BVH order.
    pub first_prim: Vec<u32>,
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
            groups,
            nodes: Vec::with_capacity(bvh2.nodes.len() / 4 + 1),
            lanes: Vec::with_capacity(triangles.len() / 4 + 1),
            open: Vec::with_capacity(OPEN_BLOCKS + 1),
        };
        if bvh2.nodes.is_empty() || triangles.is_empty() {
            return (Self::default(), Vec::new());
        }
        huge_pages::advise(&out.nodes);
        out.nodes.push(WideNode::EMPTY);
        let root = &bvh2.nodes[0];
        if root.is_leaf() {
            let tris = out.leaf_triangles(0);
            out.fill(0, vec![(0, *root.aabb(), tris)], Vec::new());
        } else {
            out.inner(0, 0);
        }
        let Collapse { nodes, lanes, .. } = out;
        let (blocks, first_prim, order) = lay_out(&lanes, triangles);
        let mut bvh = Self {
            nodes,
            blocks,
            first_prim,
            prefetch: false,
        };
        bvh.prefetch = bvh.memory_bytes() > PREFETCH_ABOVE_BYTES;
        (bvh, order)
    }

    /// Bytes of nodes, blocks and block numbers.
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of_val(self.nodes.as_slice())
            + std::mem::size_of_val(self.blocks.as_slice())
            + std::mem::size_of_val(self.first_prim.as_slice())
    }
}

fn set_child(node: &mut WideNode, slot: usize, lo: Vec3A, hi: Vec3A, child: u32) {
    for axis in 0..3 {
        node.planes[axis][slot] = lo[axis];
        node.planes[3 + axis][slot] = hi[axis];
    }
    node.child[slot] = child;
}

/// A leaf child before layout: its slot, box and triangles (input indices).
type LeafKid = (usize, Aabb, Vec<u32>);

/// A block before layout: its lanes' input triangles and how many are used.
type BlockLanes = ([u32; 4], usize);

/// Blocks with free lanes that later leaves may still go into: the most recently opened
/// ones, so that a block's leaves lie near each other in the tree.
const OPEN_BLOCKS: usize = 32;

/// The blocks of `lanes`, each block's first triangle number and the triangle order: block
/// triangle `i` is input triangle `order[i]`.
fn lay_out(
    lanes: &[BlockLanes],
    triangles: &[[Vec3A; 3]],
) -> (Vec<TriangleBlock>, Vec<u32>, Vec<u32>) {
    let mut first_prim = Vec::with_capacity(lanes.len());
    let mut order = Vec::with_capacity(triangles.len());
    for (tris, used) in lanes {
        first_prim.push(order.len() as u32);
        order.extend_from_slice(&tris[..*used]);
    }
    let mut blocks = Vec::with_capacity(lanes.len());
    huge_pages::advise(&blocks);
    blocks.par_extend(lanes.par_iter().map(|(tris, used)| {
        let v: [[Vec3A; 3]; 4] = tris.map(|t| triangles[t as usize]);
        TriangleBlock::new(&v[..*used])
    }));
    (blocks, first_prim, order)
}

struct Collapse<'a> {
    bvh2: &'a Bvh2,
    groups: Option<&'a Groups>,
    nodes: Vec<WideNode>,
    lanes: Vec<BlockLanes>,
    /// Indices into `lanes` of the blocks with free lanes, oldest first.
    open: Vec<usize>,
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
        let (leaves, inner): (Vec<_>, Vec<_>) = kids
            .iter()
            .enumerate()
            .partition(|(_, k)| nodes[**k].is_leaf());
        let leaves = leaves
            .into_iter()
            .map(|(slot, &k)| (slot, *nodes[k].aabb(), self.leaf_triangles(k)))
            .collect();
        let inner = inner.into_iter().map(|(slot, &k)| (slot, k)).collect();
        self.fill(at, leaves, inner);
    }

    /// Sets the children of wide node `at`: `leaves` laid out in blocks (one leaf of more than
    /// four triangles, which only a group of identical boxes makes, becomes a subtree of such
    /// leaves with that same box), and the inner bvh2 nodes of `inner` (slot, id) collapsed
    /// in turn below.
    fn fill(&mut self, at: usize, leaves: Vec<LeafKid>, inner: Vec<(usize, usize)>) {
        let (small, large): (Vec<_>, Vec<_>) = leaves.into_iter().partition(|l| l.2.len() <= 4);
        for (slot, aabb, child) in self.pack(small) {
            set_child(&mut self.nodes[at], slot, aabb.min, aabb.max, child);
        }
        for (slot, aabb, tris) in large {
            let index = self.nodes.len();
            self.nodes.push(WideNode::EMPTY);
            let per_child = tris.len().div_ceil(WIDTH);
            let parts = tris
                .chunks(per_child)
                .enumerate()
                .map(|(s, chunk)| (s, aabb, chunk.to_vec()))
                .collect();
            self.fill(index, parts, Vec::new());
            set_child(&mut self.nodes[at], slot, aabb.min, aabb.max, index as u32);
        }
        for (slot, k) in inner {
            let index = self.nodes.len();
            self.nodes.push(WideNode::EMPTY);
            self.inner(index, k);
            let aabb = self.bvh2.nodes[k].aabb();
            set_child(&mut self.nodes[at], slot, aabb.min, aabb.max, index as u32);
        }
    }

    /// The input triangles of bvh2 leaf `id`.
    fn leaf_triangles(&self, id: usize) -> Vec<u32> {
        let node = &self.bvh2.nodes[id];
        let first = node.first_index as usize;
        let prims = &self.bvh2.primitive_indices[first..first + node.prim_count as usize];
        match self.groups {
            None => prims.to_vec(),
            Some(g) => prims.iter().flat_map(|&p| g.members(p)).copied().collect(),
        }
    }

    /// Lays out leaves of one to four triangles, each a run of one block's lanes: largest
    /// first, each into the fullest open block it fits ([`OPEN_BLOCKS`]) or a new one.
    /// Returns their child references.
    fn pack(&mut self, mut leaves: Vec<LeafKid>) -> Vec<(usize, Aabb, u32)> {
        leaves.sort_by_key(|l| std::cmp::Reverse(l.2.len()));
        let mut refs = Vec::with_capacity(leaves.len());
        for (slot, aabb, tris) in leaves {
            let n = tris.len();
            // Best fit: the fullest open block with room.
            let fits = (0..self.open.len())
                .filter(|&at| self.lanes[self.open[at]].1 + n <= 4)
                .max_by_key(|&at| (self.lanes[self.open[at]].1, at));
            let (at, block) = match fits {
                Some(at) => (at, self.open[at]),
                None => {
                    let block = self.lanes.len();
                    assert!(
                        block <= BLOCK_MASK as usize,
                        "BVH: more than 2^27 triangle blocks"
                    );
                    self.lanes.push(([0; 4], 0));
                    self.open.push(block);
                    if self.open.len() > OPEN_BLOCKS {
                        self.open.remove(0);
                    }
                    (self.open.len() - 1, block)
                }
            };
            let (lanes, used) = &mut self.lanes[block];
            lanes[*used..*used + n].copy_from_slice(&tris);
            let mask = ((1u32 << n) - 1) << *used;
            *used += n;
            if *used == 4 {
                self.open.remove(at);
            }
            refs.push((slot, aabb, LEAF | (mask << LANES_SHIFT) | block as u32));
        }
        refs
    }
}
