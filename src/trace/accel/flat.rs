//! Scenes of a few dozen triangles (a Cornell box) are traced without a tree: every triangle is
//! tested, eight at a time in the lanes of one AVX register. With so few triangles a BVH costs
//! more in node tests, sorting and stack traffic than it saves.
//!
//! Each lane runs the operations of the scalar watertight test of [`super::triangle`] in the
//! same order, as [`super::block`] does for four lanes, so a hit's distance and barycentrics
//! are the scalar test's bit for bit. Triangles are tested largest first; the last block is
//! padded with copies of its last triangle, which report the same primitive and distance and
//! so change no answer.
//!
//! Sixteen lanes in AVX-512 registers traced the same rays per second, and slowed the Cornell
//! box render by 4 % (2.30 against 2.22 s): while 512-bit instructions run, the shading code
//! around them gets fewer execution ports (docs/performance.md).

use glam::Vec3A;

use super::hit::Hit;
use super::triangle::RayFrame;
use super::woop8::woop8;
use crate::trace::simd::F8;

/// Up to this many triangles every one is tested instead of a BVH. Measured with single rays
/// from inside closed spheres (closest hit and occlusion, one thread): the flat test takes
/// 78 against 139 ns a query at 36 triangles, 95 against 127 at 64, 109 against 124 at 80,
/// the same at 100, and loses from there on (170 against 132 at 168).
pub const MAX_FLAT_TRIANGLES: usize = 64;

/// All of a small scene's triangles in blocks of eight.
#[derive(Debug, Clone, Default)]
pub struct FlatSet {
    blocks: Vec<Block8>,
    /// The largest coordinate magnitude of any vertex.
    max_abs: f32,
}

impl FlatSet {
    /// `tris[i]` is BVH triangle `i`, in the BVH's frame.
    pub fn new(tris: &[[Vec3A; 3]]) -> Self {
        // Largest first: a shadow ray stops at its first hit, and a closest-hit search drops
        // later lanes at the distance test once a near hit is known.
        let mut order: Vec<u32> = (0..tris.len() as u32).collect();
        let area = |i: u32| {
            let [a, b, c] = tris[i as usize];
            (b - a).cross(c - a).length()
        };
        order.sort_by(|&i, &j| area(j).total_cmp(&area(i)));
        let blocks = order
            .chunks(8)
            .map(|prims| Block8::new(tris, prims))
            .collect();
        let max_abs = tris
            .iter()
            .flatten()
            .fold(0.0f32, |m, p| m.max(p.abs().max_element()));
        Self { blocks, max_abs }
    }

    pub(super) fn blocks(&self) -> &[Block8] {
        &self.blocks
    }

    pub(super) fn max_abs(&self) -> f32 {
        self.max_abs
    }

    pub fn memory_bytes(&self) -> usize {
        self.blocks.len() * size_of::<Block8>()
    }

    /// The closest hit within `(0, t_max)`, in the BVH frame.
    ///
    /// # Safety
    /// The CPU must support AVX.
    pub unsafe fn closest(&self, ray: &RayFrame, t_max: f32) -> Option<Hit> {
        // SAFETY: the caller's promise.
        unsafe {
            match ray.kz {
                0 => search::<0, false>(&self.blocks, ray, t_max),
                1 => search::<1, false>(&self.blocks, ray, t_max),
                _ => search::<2, false>(&self.blocks, ray, t_max),
            }
        }
    }

    /// True when any triangle is hit within `(0, t_max)`.
    ///
    /// # Safety
    /// The CPU must support AVX.
    pub unsafe fn any(&self, ray: &RayFrame, t_max: f32) -> bool {
        // SAFETY: the caller's promise.
        let hit = unsafe {
            match ray.kz {
                0 => search::<0, true>(&self.blocks, ray, t_max),
                1 => search::<1, true>(&self.blocks, ray, t_max),
                _ => search::<2, true>(&self.blocks, ray, t_max),
            }
        };
        hit.is_some()
    }
}

/// `v[vertex][axis]` holds that coordinate of each lane's triangle; `prim[lane]` is the
/// triangle's index in BVH order.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(32))]
pub(super) struct Block8 {
    pub(super) v: [[[f32; 8]; 3]; 3],
    pub(super) prim: [u32; 8],
}

impl Block8 {
    /// Triangles `tris[prims[..]]`; missing lanes repeat the last.
    fn new(tris: &[[Vec3A; 3]], prims: &[u32]) -> Self {
        let prim = |l: usize| prims[l.min(prims.len() - 1)];
        Self {
            v: std::array::from_fn(|vertex| {
                std::array::from_fn(|axis| {
                    std::array::from_fn(|l| tris[prim(l) as usize][vertex][axis])
                })
            }),
            prim: std::array::from_fn(prim),
        }
    }
}

/// The closest hit within `(0, t_max)`, or with `ANY` any hit (reported as a dummy). The lane
/// test ([`woop8`]) sits in a closure so that it inlines here, with this function's target
/// feature; both searches share its set-up.
#[target_feature(enable = "avx")]
fn search<const KZ: usize, const ANY: bool>(
    blocks: &[Block8],
    ray: &RayFrame,
    t_max: f32,
) -> Option<Hit> {
    let axes = [(KZ + 1) % 3, (KZ + 2) % 3, KZ];
    let o = axes.map(|a| F8::splat(ray.origin[a]));
    let s = [ray.sx, ray.sy, ray.sz].map(|v| F8::splat(v));
    let test = |block: &Block8, t_max: f32| {
        let vertex = |i: usize, a: usize| F8::from_array(block.v[i][axes[a]]);
        woop8!(vertex, o, s, F8::splat(t_max))
    };
    if ANY {
        return blocks.iter().find_map(|block| {
            test(block, t_max).map(|_| Hit {
                prim: 0,
                t: 0.0,
                b: [0.0; 3],
            })
        });
    }
    // Blocks in turn, each against the nearest hit so far, so that a later block's lanes
    // beyond it drop out at the distance test. (Keeping the nearest lane by lane and testing
    // every block against the caller's `t_max` measured 10 % slower.)
    let mut t_max = t_max;
    let mut best = None;
    for block in blocks {
        let Some(h) = test(block, t_max) else {
            continue;
        };
        let masked = F8::splat(f32::INFINITY).blend(h.t, h.mask);
        let nearest = masked.min_lane();
        let lane = masked.eq(F8::splat(nearest)).bits().trailing_zeros() as usize;
        let (e, inv) = (h.e.map(|v| v.to_array()), h.inv_det.to_array());
        t_max = nearest;
        best = Some(Hit {
            prim: block.prim[lane],
            t: nearest,
            b: [
                e[0][lane] * inv[lane],
                e[1][lane] * inv[lane],
                e[2][lane] * inv[lane],
            ],
        });
    }
    best
}
