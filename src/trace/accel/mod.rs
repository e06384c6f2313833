//! The acceleration structure: a BVH built by obvhs (PLOC, reinsertion and SAH leaf collapse,
//! in parallel), collapsed into 8-wide nodes with full-precision SoA child boxes and leaves in
//! 4-triangle SoA blocks that sibling leaves share ([`wide`]), traversed here with SIMD node
//! and triangle tests ([`node`], [`block`]) and the watertight triangle test of [`triangle`].
//! Scenes of up to
//! [`flat::MAX_FLAT_TRIANGLES`] triangles trace single rays through [`flat`] instead, which
//! tests every triangle, and packets from one origin through [`flat_packet`], which tests those
//! the packet's frustum does not cull.
//!
//! Its parts: the build ([`build_space`], [`duplicates`], [`wide`], [`huge_pages`]); the node
//! test ([`node`]); the triangle tests ([`triangle`], [`block`], and [`woop8`] for eight lanes);
//! the traversals ([`traverse`] and its [`stack`] for single rays, [`packet`] for eight rays,
//! [`flat`] and [`flat_packet`] for small scenes), which return a [`Hit`] ([`hit`]).
//!
//! The BVH lives in a frame scaled by a power of two (exact in floating point) that brings the
//! scene to about 16 units, so that no scene scale comes near the limits of `f32` in the slab
//! test's products; node boxes are built from triangle bounds padded by a few ulps. A scene
//! with far outliers is framed and built as [`build_space`] describes.

use std::time::{Duration, Instant};

use glam::{Vec3, Vec3A};
use obvhs::{BvhBuildParams, aabb::Aabb, bvh2::builder::build_bvh2};

use rayon::prelude::*;

mod block;
mod build_space;
mod duplicates;
#[cfg(target_arch = "x86_64")]
mod flat;
#[cfg(target_arch = "x86_64")]
mod flat_packet;
mod hit;
mod huge_pages;
mod node;
#[cfg(target_arch = "x86_64")]
mod packet;
#[cfg(target_arch = "x86_64")]
mod packet_frustum;
mod stack;
mod traverse;
pub(super) mod triangle;
mod wide;
#[cfg(target_arch = "x86_64")]
mod woop8;

use build_space::{Core, refit};
use duplicates::group_identical;
#[cfg(target_arch = "x86_64")]
use flat::{FlatSet, MAX_FLAT_TRIANGLES};
pub use hit::Hit;
use hit::{Accept, Every, Where};
use node::NodeRay;
use triangle::RayFrame;
use wide::WideBvh;

/// Scene extent that the BVH frame is scaled to (2⁴).
const TARGET_EXTENT_LOG2: i32 = 4;

/// From this many triangles on, the BVH is built with obvhs's `very_fast_build` preset instead
/// of `medium_build` (no post-collapse reinsertion, PLOC's minimum search distance): on 2 cores
/// it halves the build of 1M triangles, and the rays traced through the two differ little.
const LARGE_SCENE_TRIANGLES: usize = 1 << 18;

fn build_params(triangles: usize) -> BvhBuildParams {
    let mut params = if triangles >= LARGE_SCENE_TRIANGLES {
        BvhBuildParams::very_fast_build()
    } else {
        BvhBuildParams::medium_build()
    };
    params.max_prims_per_leaf = MAX_LEAF_TRIANGLES;
    params
}

/// Largest leaf obvhs's SAH collapse may make: a block's four lanes (leaves of one node share
/// blocks, [`wide`]).
const MAX_LEAF_TRIANGLES: u32 = 4;

pub struct Accel {
    bvh: WideBvh,
    triangles: usize,
    scale: f32,
    inv_scale: f32,
    /// Whether the CPU runs the 8-wide AVX node test.
    avx: bool,
    /// Whether it also has FMA, for the frustum packets of [`flat_packet`].
    fma: bool,
    /// Every triangle in blocks of eight, for scenes so small that testing them all beats the
    /// BVH (only where the CPU has AVX).
    #[cfg(target_arch = "x86_64")]
    flat: Option<FlatSet>,
    pub build_time: Duration,
}

impl Accel {
    /// Builds the BVH over world-space triangles. Returns it with the order in which the caller
    /// must lay out its per-triangle data: BVH triangle `i` is input triangle `order[i]`.
    pub fn build(triangles: &[[Vec3; 3]]) -> (Self, Vec<u32>) {
        let start = Instant::now();
        let (lo, hi) = triangles
            .par_iter()
            .map(|t| (t[0].min(t[1]).min(t[2]), t[0].max(t[1]).max(t[2])))
            .reduce(
                || (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
                |a, b| (a.0.min(b.0), a.1.max(b.1)),
            );
        // Far outliers: the frame fits the core, and obvhs builds in a warped space.
        let core = Core::of(triangles);
        let extent = match &core {
            Some(c) => c.extent(triangles),
            None => (hi - lo).max_element(),
        };
        let scale = if triangles.is_empty() || extent.is_nan() || extent <= 0.0 {
            1.0
        } else {
            let max_abs = lo.abs().max(hi.abs()).max_element();
            let mut k = TARGET_EXTENT_LOG2 - extent.log2().ceil() as i32;
            // Keep scaled coordinates comfortably finite (also below a far outlier, when the
            // extent is the core's).
            while k > -100 && max_abs * 2f32.powi(k) > 1e30 {
                k -= 1;
            }
            2f32.powi(k.clamp(-100, 100))
        };
        // The triangles in the BVH frame are computed where they are used rather than kept
        // in an array of their own (48 MB of fresh pages for 1M triangles).
        let scaled = |t: &[Vec3; 3]| t.map(|p| Vec3A::from(p * scale));
        let (bvh, order) = if triangles.is_empty() {
            (WideBvh::default(), Vec::new())
        } else {
            let mut boxes: Vec<Aabb> = Vec::with_capacity(triangles.len());
            huge_pages::advise(&boxes);
            boxes.par_extend(triangles.par_iter().map(|t| padded_bounds(&scaled(t))));
            let groups = group_identical(&boxes);
            let unique = groups.as_ref().map_or(&boxes, |g| &g.boxes);
            let params = build_params(unique.len());
            let bvh2 = match &core {
                None => build_bvh2(unique, params, &mut Duration::default()),
                Some(core) => {
                    let warped = core.warp_boxes(unique, scale);
                    let mut bvh2 = build_bvh2(&warped, params, &mut Duration::default());
                    refit(&mut bvh2, unique);
                    bvh2
                }
            };
            WideBvh::from_bvh2(&bvh2, triangles, scale, groups.as_ref())
        };
        #[cfg(target_arch = "x86_64")]
        let avx = std::arch::is_x86_feature_detected!("avx");
        #[cfg(not(target_arch = "x86_64"))]
        let avx = false;
        #[cfg(target_arch = "x86_64")]
        let fma = avx && std::arch::is_x86_feature_detected!("fma");
        #[cfg(not(target_arch = "x86_64"))]
        let fma = false;
        #[cfg(target_arch = "x86_64")]
        let flat =
            (avx && !triangles.is_empty() && triangles.len() <= MAX_FLAT_TRIANGLES).then(|| {
                let ordered: Vec<[Vec3A; 3]> = order
                    .iter()
                    .map(|&i| scaled(&triangles[i as usize]))
                    .collect();
                FlatSet::new(&ordered)
            });
        (
            Self {
                bvh,
                triangles: triangles.len(),
                scale,
                inv_scale: 1.0 / scale,
                avx,
                fma,
                #[cfg(target_arch = "x86_64")]
                flat,
                build_time: start.elapsed(),
            },
            order,
        )
    }

    pub fn triangle_count(&self) -> usize {
        self.triangles
    }

    /// Bytes held by the BVH nodes, triangle blocks and block numbers (and a small scene's
    /// flat set).
    pub fn memory_bytes(&self) -> usize {
        #[cfg(target_arch = "x86_64")]
        let flat = self.flat.as_ref().map_or(0, FlatSet::memory_bytes);
        #[cfg(not(target_arch = "x86_64"))]
        let flat = 0;
        self.bvh.memory_bytes() + flat
    }

    /// The triangle test's frame of a ray, in the BVH frame.
    fn frame(&self, origin: Vec3, dir: Vec3) -> RayFrame {
        RayFrame::new(Vec3A::from(origin * self.scale), Vec3A::from(dir))
    }

    /// The node test's and the triangle test's forms of a ray, in the BVH frame.
    fn ray(&self, origin: Vec3, dir: Vec3) -> (NodeRay, RayFrame) {
        let frame = self.frame(origin, dir);
        let d = Vec3A::from(dir);
        // A finite, nonzero inverse with the sign of the component (also for -0.0).
        let inv = |c: f32| {
            let m = c.abs().max(1e-20);
            if c.is_sign_negative() {
                -1.0 / m
            } else {
                1.0 / m
            }
        };
        (
            NodeRay::new(frame.origin, Vec3A::new(inv(d.x), inv(d.y), inv(d.z))),
            frame,
        )
    }

    /// Whether a ray can be traced: a finite origin in the BVH frame, a finite nonzero
    /// direction and a `t_max` that is not NaN. Other rays hit nothing. (The node test is exact
    /// about boxes only for such rays; a NaN one would enter every child.)
    #[inline(always)]
    fn traceable(&self, origin: Vec3, dir: Vec3, t_max: f32) -> bool {
        (origin * self.scale).is_finite() && dir.is_finite() && dir != Vec3::ZERO && !t_max.is_nan()
    }

    /// The closest hit along `origin + t·dir`, `0 < t < t_max`; `dir` should be unit length.
    /// A ray with a non-finite origin or direction, a zero direction or a NaN `t_max` hits
    /// nothing.
    pub fn closest_hit(&self, origin: Vec3, dir: Vec3, t_max: f32) -> Option<Hit> {
        self.closest(origin, dir, t_max, &Every)
    }

    /// [`Self::closest_hit`] among the hits that `accept(prim, barycentrics)` keeps: the
    /// nearest kept one (a cut-out's holes are not hits). Traced through the BVH, one ray at a
    /// time; the plain queries never pay for it.
    pub fn closest_hit_where(
        &self,
        origin: Vec3,
        dir: Vec3,
        t_max: f32,
        accept: impl Fn(u32, [f32; 3]) -> bool,
    ) -> Option<Hit> {
        self.closest(origin, dir, t_max, &Where(accept))
    }

    #[inline(always)]
    fn closest<A: Accept>(&self, origin: Vec3, dir: Vec3, t_max: f32, a: &A) -> Option<Hit> {
        if self.bvh.nodes.is_empty() || !self.traceable(origin, dir, t_max) {
            return None;
        }
        let t = t_max * self.scale;
        #[cfg(target_arch = "x86_64")]
        if A::ALL
            && let Some(flat) = &self.flat
        {
            // SAFETY: `flat` is built only where the CPU reports AVX.
            let hit = unsafe { flat.closest(&self.frame(origin, dir), t) };
            return hit.map(|h| Hit {
                t: h.t * self.inv_scale,
                ..h
            });
        }
        let (node_ray, frame) = self.ray(origin, dir);
        let b = &self.bvh;
        let hit = match (self.avx, frame.kz) {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `avx` is set only where the CPU reports AVX.
            (true, 0) => unsafe { traverse::closest_avx::<0, A>(b, &node_ray, &frame, t, a) },
            #[cfg(target_arch = "x86_64")]
            (true, 1) => unsafe { traverse::closest_avx::<1, A>(b, &node_ray, &frame, t, a) },
            #[cfg(target_arch = "x86_64")]
            (true, _) => unsafe { traverse::closest_avx::<2, A>(b, &node_ray, &frame, t, a) },
            (_, 0) => traverse::closest_portable::<0, A>(b, &node_ray, &frame, t, a),
            (_, 1) => traverse::closest_portable::<1, A>(b, &node_ray, &frame, t, a),
            _ => traverse::closest_portable::<2, A>(b, &node_ray, &frame, t, a),
        };
        hit.map(|h| Hit {
            t: h.t * self.inv_scale,
            ..h
        })
    }

    /// [`Self::closest_hit`] for eight rays at once. Coherent rays (a pixel's camera rays) are
    /// traced as one packet where the CPU has AVX and all eight share a dominant axis: through
    /// the BVH, or in a small scene against the triangles that the packet's frustum does not
    /// cull where they also share their origin (`flat_packet.rs`). The distances found
    /// are the single-ray ones either way.
    pub fn closest_hit8(&self, rays: &[(Vec3, Vec3); 8], t_max: f32) -> [Option<Hit>; 8] {
        #[cfg(target_arch = "x86_64")]
        if !self.all_traceable(rays, t_max) {
            return rays.map(|(o, d)| self.closest_hit(o, d, t_max));
        }
        #[cfg(target_arch = "x86_64")]
        if let Some(flat) = self.flat.as_ref().filter(|_| self.fma) {
            let mut hits = [None; 8];
            // SAFETY: `flat` is built only where the CPU reports AVX, and `fma` set only where
            // it reports FMA.
            if unsafe { flat.closest8(rays, self.scale, t_max, &mut hits) } {
                return hits;
            }
        }
        #[cfg(target_arch = "x86_64")]
        if let Some((kz, packet)) = self.packet(rays, t_max) {
            let b = &self.bvh;
            // SAFETY: `packet` returns one only where the CPU reports AVX.
            let hits = unsafe {
                match kz {
                    0 => packet::closest::<0>(b, &packet),
                    1 => packet::closest::<1>(b, &packet),
                    _ => packet::closest::<2>(b, &packet),
                }
            };
            return hits.map(|h| {
                h.map(|h| Hit {
                    t: h.t * self.inv_scale,
                    ..h
                })
            });
        }
        rays.map(|(o, d)| self.closest_hit(o, d, t_max))
    }

    /// [`Self::occluded`] for eight rays at once, as a bit mask (bit `i` for ray `i`), traced as
    /// a packet where [`Self::closest_hit8`] would trace one. Shadow rays from one light towards
    /// the points a pixel's camera rays hit, or any rays from one point, form such packets.
    pub fn occluded8(&self, rays: &[(Vec3, Vec3); 8], t_max: f32) -> u8 {
        #[cfg(target_arch = "x86_64")]
        if !self.all_traceable(rays, t_max) {
            return rays.iter().enumerate().fold(0, |mask, (l, &(o, d))| {
                mask | (u8::from(self.occluded(o, d, t_max)) << l)
            });
        }
        #[cfg(target_arch = "x86_64")]
        if let Some(flat) = self.flat.as_ref().filter(|_| self.fma) {
            // SAFETY: as in `closest_hit8`.
            if let Some(mask) = unsafe { flat.occluded8(rays, self.scale, t_max) } {
                return mask;
            }
        }
        #[cfg(target_arch = "x86_64")]
        if let Some((kz, packet)) = self.packet(rays, t_max) {
            let b = &self.bvh;
            // SAFETY: `packet` returns one only where the CPU reports AVX.
            return unsafe {
                match kz {
                    0 => packet::occluded::<0>(b, &packet),
                    1 => packet::occluded::<1>(b, &packet),
                    _ => packet::occluded::<2>(b, &packet),
                }
            };
        }
        rays.iter().enumerate().fold(0, |mask, (l, &(o, d))| {
            mask | (u8::from(self.occluded(o, d, t_max)) << l)
        })
    }

    /// Whether all eight rays are [`Self::traceable`]: packets take only those, and a ray that
    /// is not goes one by one with the others.
    #[cfg(target_arch = "x86_64")]
    fn all_traceable(&self, rays: &[(Vec3, Vec3); 8], t_max: f32) -> bool {
        rays.iter().all(|&(o, d)| self.traceable(o, d, t_max))
    }

    /// The eight rays as a BVH packet and their shared dominant axis, where the CPU has AVX and
    /// they share one.
    #[cfg(target_arch = "x86_64")]
    fn packet(&self, rays: &[(Vec3, Vec3); 8], t_max: f32) -> Option<(usize, packet::Packet)> {
        if !self.avx || self.bvh.nodes.is_empty() {
            return None;
        }
        // SAFETY: `avx` is set only where the CPU reports AVX.
        unsafe { packet::prepare(rays, self.scale, t_max) }
    }

    /// True when anything lies along `origin + t·dir` for `0 < t < t_max`; false for the rays
    /// that [`Self::closest_hit`] does not trace.
    pub fn occluded(&self, origin: Vec3, dir: Vec3, t_max: f32) -> bool {
        self.any(origin, dir, t_max, &Every)
    }

    /// [`Self::occluded`] by the hits that `accept(prim, barycentrics)` keeps, as
    /// [`Self::closest_hit_where`].
    pub fn occluded_where(
        &self,
        origin: Vec3,
        dir: Vec3,
        t_max: f32,
        accept: impl Fn(u32, [f32; 3]) -> bool,
    ) -> bool {
        self.any(origin, dir, t_max, &Where(accept))
    }

    #[inline(always)]
    fn any<A: Accept>(&self, origin: Vec3, dir: Vec3, t_max: f32, a: &A) -> bool {
        if self.bvh.nodes.is_empty() || !self.traceable(origin, dir, t_max) {
            return false;
        }
        let t = t_max * self.scale;
        #[cfg(target_arch = "x86_64")]
        if A::ALL
            && let Some(flat) = &self.flat
        {
            // SAFETY: `flat` is built only where the CPU reports AVX.
            return unsafe { flat.any(&self.frame(origin, dir), t) };
        }
        let (node_ray, frame) = self.ray(origin, dir);
        let b = &self.bvh;
        match (self.avx, frame.kz) {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `avx` is set only where the CPU reports AVX.
            (true, 0) => unsafe { traverse::any_avx::<0, A>(b, &node_ray, &frame, t, a) },
            #[cfg(target_arch = "x86_64")]
            (true, 1) => unsafe { traverse::any_avx::<1, A>(b, &node_ray, &frame, t, a) },
            #[cfg(target_arch = "x86_64")]
            (true, _) => unsafe { traverse::any_avx::<2, A>(b, &node_ray, &frame, t, a) },
            (_, 0) => traverse::any_portable::<0, A>(b, &node_ray, &frame, t, a),
            (_, 1) => traverse::any_portable::<1, A>(b, &node_ray, &frame, t, a),
            _ => traverse::any_portable::<2, A>(b, &node_ray, &frame, t, a),
        }
    }
}

/// Triangle bounds grown by a few ulps of their largest coordinate, so that the quantised node
/// boxes and the slab test cannot cull a ray that the watertight test would accept.
fn padded_bounds(t: &[Vec3A; 3]) -> Aabb {
    let lo = t[0].min(t[1]).min(t[2]);
    let hi = t[0].max(t[1]).max(t[2]);
    let pad = lo.abs().max(hi.abs()).max_element() * (4.0 * f32::EPSILON) + f32::MIN_POSITIVE;
    Aabb::new(lo - pad, hi + pad)
}

#[cfg(test)]
mod tests;

#[cfg(test)]
mod hostile_rays;
