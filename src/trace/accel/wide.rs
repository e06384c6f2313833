//! The CPU layout of the BVH: obvhs builds a binary tree (PLOC, reinsertion, SAH leaf collapse);
//! here it is collapsed into 8-wide nodes with full-precision child boxes in SoA, one array per
//! axis and side, so that a ray tests all eight children with a handful of SIMD operations
//! (the layout of Embree's BVH8), and leaves hold their triangles in blocks of four in SoA (see
//! [`super::block`]), tested together.
//!
//! obvhs's own wide form, the CWBVH, quantises child boxes to 8 bits, which suits GPUs whose
//! bandwidth is the limit; on a CPU the decoding costs more than the memory it saves, and
//! obvhs's conversion to it runs on one thread (70 % of a 1M-triangle build).

use glam::{Vec3, Vec3A};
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
    /// Collapses `bvh2` (over `triangles` scaled by `scale` into the caller's frame, or over
    /// the boxes of `groups` of them). Returns the tree and the triangle order its blocks use:
    /// block triangle `i` is input triangle `order[i]`.
    pub fn from_bvh2(
        bvh2: &Bvh2,
        triangles: &[[Vec3; 3]],
        scale: f32,
        groups: Option<&Groups>,
    ) -> (Self, Vec<u32>) {
        let mut out = Collapse {
            bvh2,
            groups,
            nodes: Vec::with_capacity(bvh2.nodes.len() / 4 + 1),
            lanes: Vec::with_capacity(triangles.len() / 4 + 1),
            open: Default::default(),
        };
        if bvh2.nodes.is_empty() || triangles.is_empty() {
            return (Self::default(), Vec::new());
        }
        huge_pages::advise(&out.nodes);
        out.nodes.push(WideNode::EMPTY);
        let root = &bvh2.nodes[0];
        if root.is_leaf() {
            let first = root.first_index as usize;
            let prims = &bvh2.primitive_indices[first..first + root.prim_count as usize];
            let tris: Vec<u32> = match groups {
                None => prims.to_vec(),
                Some(g) => prims.iter().flat_map(|&p| g.members(p)).copied().collect(),
            };
            let child = match SmallLeaf::of(0, *root.aabb(), &tris) {
                Some(leaf) => {
                    out.pack(0, &mut [leaf]);
                    None
                }
                None => Some(out.subtree(&tris, *root.aabb())),
            };
            if let Some(child) = child {
                set_child(
                    &mut out.nodes[0],
                    0,
                    root.aabb().min,
                    root.aabb().max,
                    child,
                );
            }
        } else {
            out.inner(0, 0);
        }
        let Collapse { nodes, lanes, .. } = out;
        let (blocks, first_prim, order) = lay_out(&lanes, triangles, scale);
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

/// A leaf child of at most four triangles before layout: its slot, box and triangles (input
/// indices, the first `n`).
#[derive(Clone, Copy)]
struct SmallLeaf {
    slot: usize,
    aabb: Aabb,
    tris: [u32; 4],
    n: usize,
}

/// A block before layout: its lanes' input triangles and how many are used.
type BlockLanes = ([u32; 4], usize);

/// How far back (in blocks opened) a block with free lanes may still take a leaf, so that a
/// block's leaves lie near each other in the tree.
const OPEN_WINDOW: usize = 32;

/// The blocks of `lanes`, each block's first triangle number and the triangle order: block
/// triangle `i` is input triangle `order[i]`.
fn lay_out(
    lanes: &[BlockLanes],
    triangles: &[[Vec3; 3]],
    scale: f32,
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
        let v: [[Vec3A; 3]; 4] =
            tris.map(|t| triangles[t as usize].map(|p| Vec3A::from(p * scale)));
        TriangleBlock::new(&v[..*used])
    }));
    (blocks, first_prim, order)
}

struct Collapse<'a> {
    bvh2: &'a Bvh2,
    groups: Option<&'a Groups>,
    nodes: Vec<WideNode>,
    lanes: Vec<BlockLanes>,
    /// `open[f]`: the blocks with `f` free lanes (`1..=3`), most recently opened last.
    open: [Vec<usize>; 4],
}

impl Collapse<'_> {
    /// Fills wide node `at` with the up-to-eight descendants of inner bvh2 node `id` found by
    /// repeatedly opening the inner child of largest surface area (the usual greedy collapse).
    fn inner(&mut self, at: usize, id: usize) {
        let nodes = &self.bvh2.nodes;
        let first = nodes[id].first_index as usize;
        let mut kids = [0usize; WIDTH];
        (kids[0], kids[1]) = (first, first + 1);
        let mut count = 2;
        while count < WIDTH {
            let widest = kids[..count]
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
            kids[count] = f + 1;
            count += 1;
        }
        let mut leaves = [None; WIDTH];
        for (slot, &k) in kids[..count].iter().enumerate() {
            let node = &nodes[k];
            let aabb = *node.aabb();
            if !node.is_leaf() {
                continue;
            }
            let start = node.first_index as usize;
            let prims = &self.bvh2.primitive_indices[start..start + node.prim_count as usize];
            let small = match self.groups {
                None => SmallLeaf::of(slot, aabb, prims),
                Some(g) => {
                    let tris: Vec<u32> =
                        prims.iter().flat_map(|&p| g.members(p)).copied().collect();
                    SmallLeaf::of(slot, aabb, &tris).or_else(|| {
                        let child = self.subtree(&tris, aabb);
                        set_child(&mut self.nodes[at], slot, aabb.min, aabb.max, child);
                        None
                    })
                }
            };
            leaves[slot] = small;
        }
        let mut leaves: Vec<SmallLeaf> = leaves.into_iter().flatten().collect();
        self.pack(at, &mut leaves);
        for (slot, &k) in kids[..count].iter().enumerate() {
            let node = &self.bvh2.nodes[k];
            if node.is_leaf() {
                continue;
            }
            let index = self.nodes.len();
            self.nodes.push(WideNode::EMPTY);
            self.inner(index, k);
            set_child(
                &mut self.nodes[at],
                slot,
                node.aabb().min,
                node.aabb().max,
                index as u32,
            );
        }
    }

    /// A leaf of more than four triangles (only a group of identical boxes makes one) as an
    /// 8-wide subtree of leaves with that same box; returns its node's index.
    fn subtree(&mut self, tris: &[u32], aabb: Aabb) -> u32 {
        let index = self.nodes.len();
        self.nodes.push(WideNode::EMPTY);
        let per_child = tris.len().div_ceil(WIDTH);
        let mut leaves = Vec::with_capacity(WIDTH);
        for (slot, chunk) in tris.chunks(per_child).enumerate() {
            match SmallLeaf::of(slot, aabb, chunk) {
                Some(leaf) => leaves.push(leaf),
                None => {
                    let child = self.subtree(chunk, aabb);
                    set_child(&mut self.nodes[index], slot, aabb.min, aabb.max, child);
                }
            }
        }
        self.pack(index, &mut leaves);
        index as u32
    }

    /// Lays out leaves of node `at`, each a run of one block's lanes: largest first, each into
    /// the open block with the fewest free lanes that it fits (the most recent of those, and
    /// none opened more than [`OPEN_WINDOW`] blocks ago) or a new one.
    fn pack(&mut self, at: usize, leaves: &mut [SmallLeaf]) {
        leaves.sort_by_key(|l| std::cmp::Reverse(l.n));
        for leaf in leaves.iter() {
            let n = leaf.n;
            let recent = self.lanes.len().saturating_sub(OPEN_WINDOW);
            let mut found = None;
            for free in n..4 {
                let open = &mut self.open[free];
                if open.last().is_some_and(|&b| b < recent) {
                    // Those below were pushed earlier: nearly all older still.
                    open.clear();
                }
                if let Some(b) = open.pop() {
                    found = Some(b);
                    break;
                }
            }
            let block = found.unwrap_or_else(|| {
                self.lanes.push(([0; 4], 0));
                self.lanes.len() - 1
            });
            assert!(
                block <= BLOCK_MASK as usize,
                "BVH: more than 2^27 triangle blocks"
            );
            let (lanes, used) = &mut self.lanes[block];
            lanes[*used..*used + n].copy_from_slice(&leaf.tris[..n]);
            let mask = ((1u32 << n) - 1) << *used;
            *used += n;
            if *used < 4 {
                self.open[4 - *used].push(block);
            }
            let child = LEAF | (mask << LANES_SHIFT) | block as u32;
            set_child(
                &mut self.nodes[at],
                leaf.slot,
                leaf.aabb.min,
                leaf.aabb.max,
                child,
            );
        }
    }
}

impl SmallLeaf {
    /// The leaf of `tris` where they are at most four.
    fn of(slot: usize, aabb: Aabb, tris: &[u32]) -> Option<Self> {
        (tris.len() <= 4).then(|| {
            let mut t = [0; 4];
            t[..tris.len()].copy_from_slice(tris);
            Self {
                slot,
                aabb,
                tris: t,
                n: tris.len(),
            }
        })
    }
}
