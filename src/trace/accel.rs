//! The acceleration structure: a BVH built by obvhs (PLOC, reinsertion and SAH leaf collapse,
//! in parallel), collapsed into 8-wide nodes with full-precision SoA child boxes and leaves of
//! 4-triangle SoA blocks ([`super::wide`]), traversed here with SIMD node and triangle tests
//! ([`super::node`], [`super::block`]) and the watertight triangle test of [`super::triangle`].
//! Scenes of up to [`super::flat::MAX_FLAT_TRIANGLES`] triangles trace single rays through
//! [`super::flat`] instead, which tests every triangle, and packets from one origin through
//! [`super::flat_packet`], which tests those the packet's frustum does not cull.
//!
//! The BVH lives in a frame scaled by a power of two (exact in floating point) that brings the
//! scene to about 16 units, so that no scene scale comes near the limits of `f32` in the slab
//! test's products; node boxes are built from triangle bounds padded by a few ulps.

use std::time::{Duration, Instant};

use glam::{Vec3, Vec3A};
use obvhs::{BvhBuildParams, aabb::Aabb, bvh2::builder::build_bvh2};

use rayon::prelude::*;

use super::duplicates::group_identical;
#[cfg(target_arch = "x86_64")]
use super::flat::{FlatSet, MAX_FLAT_TRIANGLES};
use super::node::NodeRay;
use super::traverse;
use super::triangle::RayFrame;
use super::wide::WideBvh;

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

/// Largest leaf obvhs's SAH collapse may make (two 4-triangle blocks).
const MAX_LEAF_TRIANGLES: u32 = 4;

/// A closest hit: the (reordered) triangle index, the world-space distance and barycentrics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    pub prim: u32,
    pub t: f32,
    pub b: [f32; 3],
}

pub struct Accel {
    bvh: WideBvh,
    triangles: usize,
    scale: f32,
    inv_scale: f32,
    /// Whether the CPU runs the 8-wide AVX node test.
    avx: bool,
    /// Whether it also has FMA, for the frustum packets of [`super::flat_packet`].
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
        let (lo, hi) = triangles.iter().flatten().fold(
            (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
            |(lo, hi), &p| (lo.min(p), hi.max(p)),
        );
        let extent = (hi - lo).max_element();
        let scale = if triangles.is_empty() || extent.is_nan() || extent <= 0.0 {
            1.0
        } else {
            let max_abs = lo.abs().max(hi.abs()).max_element();
            let mut k = TARGET_EXTENT_LOG2 - extent.log2().ceil() as i32;
            // Keep scaled coordinates comfortably finite.
            while k > 0 && max_abs * 2f32.powi(k) > 1e30 {
                k -= 1;
            }
            2f32.powi(k.clamp(-100, 100))
        };
        let scaled: Vec<[Vec3A; 3]> = triangles
            .par_iter()
            .map(|t| t.map(|p| Vec3A::from(p * scale)))
            .collect();
        let (bvh, order) = if scaled.is_empty() {
            (WideBvh::default(), Vec::new())
        } else {
            let boxes: Vec<Aabb> = scaled.par_iter().map(padded_bounds).collect();
            let groups = group_identical(&boxes);
            let unique = groups.as_ref().map_or(&boxes, |g| &g.boxes);
            let bvh2 = build_bvh2(unique, build_params(unique.len()), &mut Duration::default());
            WideBvh::from_bvh2(&bvh2, &scaled, groups.as_ref())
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
        let flat = (avx && !scaled.is_empty() && scaled.len() <= MAX_FLAT_TRIANGLES).then(|| {
            let ordered: Vec<[Vec3A; 3]> = order.iter().map(|&i| scaled[i as usize]).collect();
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

    /// Bytes held by the BVH nodes and triangle blocks.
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

    /// The closest hit along `origin + t·dir`, `0 < t < t_max`; `dir` should be unit length.
    pub fn closest_hit(&self, origin: Vec3, dir: Vec3, t_max: f32) -> Option<Hit> {
        if self.bvh.nodes.is_empty() {
            return None;
        }
        let t = t_max * self.scale;
        #[cfg(target_arch = "x86_64")]
        if let Some(flat) = &self.flat {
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
            (true, 0) => unsafe { traverse::closest_avx::<0>(b, &node_ray, &frame, t) },
            #[cfg(target_arch = "x86_64")]
            (true, 1) => unsafe { traverse::closest_avx::<1>(b, &node_ray, &frame, t) },
            #[cfg(target_arch = "x86_64")]
            (true, _) => unsafe { traverse::closest_avx::<2>(b, &node_ray, &frame, t) },
            (_, 0) => traverse::closest_portable::<0>(b, &node_ray, &frame, t),
            (_, 1) => traverse::closest_portable::<1>(b, &node_ray, &frame, t),
            _ => traverse::closest_portable::<2>(b, &node_ray, &frame, t),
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
        if let Some(flat) = self.flat.as_ref().filter(|_| self.fma) {
            let mut hits = [None; 8];
            // SAFETY: `flat` is built only where the CPU reports AVX, and `fma` set only where
            // it reports FMA.
            if unsafe { flat.closest8(rays, self.scale, t_max, &mut hits) } {
                return hits;
            }
        }
        #[cfg(target_arch = "x86_64")]
        if self.avx && !self.bvh.nodes.is_empty() {
            let prepared = rays.map(|(o, d)| self.ray(o, d));
            let kz = prepared[0].1.kz;
            if prepared.iter().all(|(_, f)| f.kz == kz) {
                let mut packet = super::packet::Packet {
                    origin: [[0.0; 8]; 3],
                    inv_dir: [[0.0; 8]; 3],
                    shear: [[0.0; 8]; 3],
                    t_max: [t_max * self.scale; 8],
                };
                for (l, (node_ray, frame)) in prepared.iter().enumerate() {
                    let (o, inv) = (frame.origin, node_ray.inv_dir());
                    for axis in 0..3 {
                        packet.origin[axis][l] = o[axis];
                        packet.inv_dir[axis][l] = inv[axis];
                    }
                    packet.shear[0][l] = frame.sx;
                    packet.shear[1][l] = frame.sy;
                    packet.shear[2][l] = frame.sz;
                }
                let b = &self.bvh;
                // SAFETY: `avx` is set only where the CPU reports AVX.
                let hits = unsafe {
                    match kz {
                        0 => super::packet::closest::<0>(b, &packet),
                        1 => super::packet::closest::<1>(b, &packet),
                        _ => super::packet::closest::<2>(b, &packet),
                    }
                };
                return hits.map(|h| {
                    h.map(|h| Hit {
                        t: h.t * self.inv_scale,
                        ..h
                    })
                });
            }
        }
        rays.map(|(o, d)| self.closest_hit(o, d, t_max))
    }

    /// True when anything lies along `origin + t·dir` for `0 < t < t_max`.
    pub fn occluded(&self, origin: Vec3, dir: Vec3, t_max: f32) -> bool {
        if self.bvh.nodes.is_empty() {
            return false;
        }
        let t = t_max * self.scale;
        #[cfg(target_arch = "x86_64")]
        if let Some(flat) = &self.flat {
            // SAFETY: `flat` is built only where the CPU reports AVX.
            return unsafe { flat.any(&self.frame(origin, dir), t) };
        }
        let (node_ray, frame) = self.ray(origin, dir);
        let b = &self.bvh;
        match (self.avx, frame.kz) {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `avx` is set only where the CPU reports AVX.
            (true, 0) => unsafe { traverse::any_avx::<0>(b, &node_ray, &frame, t) },
            #[cfg(target_arch = "x86_64")]
            (true, 1) => unsafe { traverse::any_avx::<1>(b, &node_ray, &frame, t) },
            #[cfg(target_arch = "x86_64")]
            (true, _) => unsafe { traverse::any_avx::<2>(b, &node_ray, &frame, t) },
            (_, 0) => traverse::any_portable::<0>(b, &node_ray, &frame, t),
            (_, 1) => traverse::any_portable::<1>(b, &node_ray, &frame, t),
            _ => traverse::any_portable::<2>(b, &node_ray, &frame, t),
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
mod tests {
    use super::*;

    fn quad(scale: f32) -> Vec<[Vec3; 3]> {
        let p = |x: f32, y: f32| Vec3::new(x * scale, y * scale, 0.0);
        vec![
            [p(-1.0, -1.0), p(1.0, -1.0), p(1.0, 1.0)],
            [p(-1.0, -1.0), p(1.0, 1.0), p(-1.0, 1.0)],
        ]
    }

    #[test]
    fn hits_at_every_scale_and_reports_world_distance() {
        for scale in [1e-4, 1.0, 1e5] {
            let (accel, order) = Accel::build(&quad(scale));
            assert_eq!(order.len(), 2);
            let o = Vec3::new(0.1 * scale, 0.2 * scale, 3.0 * scale);
            let h = accel.closest_hit(o, -Vec3::Z, f32::INFINITY).expect("hit");
            assert!((h.t / (3.0 * scale) - 1.0).abs() < 1e-5, "{scale}: {}", h.t);
            assert!(accel.occluded(o, -Vec3::Z, 4.0 * scale));
            assert!(!accel.occluded(o, -Vec3::Z, 2.9 * scale));
            assert!(accel.closest_hit(o, Vec3::Z, f32::INFINITY).is_none());
        }
    }

    #[test]
    fn axis_parallel_rays_near_a_box_face_still_hit() {
        // A wall at z = 0 spanning x in [-1, 1]; a ray at x just inside the edge, along -z.
        let (accel, _) = Accel::build(&quad(1.0));
        let x = 1.0f32.next_down();
        assert!(
            accel
                .closest_hit(Vec3::new(x, 0.0, 1.0), -Vec3::Z, f32::INFINITY)
                .is_some()
        );
    }

    #[test]
    fn single_and_duplicated_triangles_build_and_hit() {
        let one = vec![quad(1.0)[0]];
        let (accel, order) = Accel::build(&one);
        assert_eq!(order, vec![0]);
        let o = Vec3::new(0.5, -0.5, 1.0);
        assert!(accel.closest_hit(o, -Vec3::Z, f32::INFINITY).is_some());
        let twice = vec![one[0], one[0], one[0]];
        let (accel, _) = Accel::build(&twice);
        assert!(accel.occluded(o, -Vec3::Z, 2.0));
    }

    /// A sphere with a box of random triangles inside, so that rays hit near and far.
    fn test_mesh() -> Vec<[Vec3; 3]> {
        let m = crate::scene::primitives::uv_sphere(40, 80, 1.0);
        let mut tris: Vec<[Vec3; 3]> = (0..m.triangle_count()).map(|t| m.triangle(t)).collect();
        let r = |k: u32| super::super::sampler::hash(k) as f32 / u32::MAX as f32 - 0.5;
        for i in 0..300u32 {
            let c = Vec3::new(r(i * 9), r(i * 9 + 1), r(i * 9 + 2)) * 1.2;
            tris.push([0, 1, 2].map(|k| {
                c + Vec3::new(r(i * 9 + 3 + k), r(i * 9 + 4 + k), r(i * 9 + 5 + k)) * 0.3
            }));
        }
        tris
    }

    /// Packets find what eight single rays find: the same hits and misses at the same
    /// distances, for coherent packets (one origin, nearby directions), scattered ones, ones
    /// whose rays differ in dominant axis (traced one by one), and with a distance limit.
    #[test]
    fn packets_agree_with_single_rays() {
        // A tree, and a small scene tested without one (flat, also for packets).
        let small = {
            let m = crate::scene::primitives::uv_sphere(4, 8, 1.0);
            let mut t: Vec<[Vec3; 3]> = (0..m.triangle_count()).map(|t| m.triangle(t)).collect();
            t.extend(test_mesh().into_iter().rev().take(12));
            t
        };
        assert!(small.len() <= MAX_FLAT_TRIANGLES);
        for tris in [test_mesh(), small] {
            packets_agree_on(&tris);
        }
    }

    fn packets_agree_on(tris: &[[Vec3; 3]]) {
        let (accel, _) = Accel::build(tris);
        let r = |k: u32| super::super::sampler::hash(k ^ 0x51ed_270b) as f32 / u32::MAX as f32;
        let (mut hits, mut rays) = (0, 0);
        for p in 0..3000u32 {
            let eye = Vec3::new(r(p * 7) - 0.5, r(p * 7 + 1) - 0.5, 3.0 + r(p * 7 + 2));
            let aim = Vec3::new(r(p * 7 + 3) - 0.5, r(p * 7 + 4) - 0.5, 0.0) * 2.5;
            let spread = if p % 3 == 0 { 0.5 } else { 0.01 };
            let packet: [(Vec3, Vec3); 8] = std::array::from_fn(|l| {
                let k = p * 64 + l as u32 * 4;
                let o = if p % 5 == 0 {
                    eye + Vec3::new(r(k), r(k + 1), 0.0) * 0.1
                } else {
                    eye
                };
                let jitter = Vec3::new(r(k + 2) - 0.5, r(k + 3) - 0.5, 0.0) * spread;
                (o, (aim + jitter - o).normalize())
            });
            let t_max = if p % 4 == 0 { 3.2 } else { f32::INFINITY };
            let got = accel.closest_hit8(&packet, t_max);
            for (l, (o, d)) in packet.iter().enumerate() {
                let want = accel.closest_hit(*o, *d, t_max);
                rays += 1;
                match (want, got[l]) {
                    (None, None) => {}
                    (Some(w), Some(g)) => {
                        hits += 1;
                        assert_eq!(w.t, g.t, "packet {p} lane {l}");
                        if w.prim == g.prim {
                            assert_eq!(w.b, g.b);
                        }
                    }
                    other => panic!("packet {p} lane {l}: {other:?}"),
                }
            }
        }
        assert!(hits > rays / 3 && hits < rays, "{hits} of {rays}");
    }

    /// Prefetching (on for trees larger than the caches) is only a hint: the same answers.
    #[test]
    fn prefetching_changes_no_answer() {
        let (mut accel, _) = Accel::build(&test_mesh());
        let r = |k: u32| super::super::sampler::hash(k) as f32 / u32::MAX as f32 - 0.5;
        let rays: Vec<(Vec3, Vec3)> = (0..2000u32)
            .map(|i| {
                let o = Vec3::new(r(i * 6), r(i * 6 + 1), r(i * 6 + 2)) * 3.0;
                let d = Vec3::new(r(i * 6 + 3), r(i * 6 + 4), r(i * 6 + 5)).normalize();
                (o, d)
            })
            .collect();
        let answers = |a: &Accel| -> Vec<(Option<Hit>, bool)> {
            rays.iter()
                .map(|(o, d)| {
                    (
                        a.closest_hit(*o, *d, f32::INFINITY),
                        a.occluded(*o, *d, 2.0),
                    )
                })
                .collect()
        };
        let before = answers(&accel);
        accel.bvh.prefetch = !accel.bvh.prefetch;
        assert_eq!(answers(&accel), before);
        assert!(before.iter().filter(|(h, _)| h.is_some()).count() > 500);
    }

    /// Thousands of copies of one triangle (collapsed geometry, instances left at the origin)
    /// once made obvhs's PLOC quadratic (32k copies: 25 s); they are grouped before the build.
    /// The bound is a guard against that, not a speed target.
    #[test]
    fn many_identical_triangles_build_quickly_and_hit() {
        let t = [Vec3::ZERO, Vec3::X, Vec3::Y];
        let (accel, order) = Accel::build(&vec![t; 40_000]);
        assert!(
            accel.build_time.as_secs_f64() < 5.0,
            "{:?}",
            accel.build_time
        );
        let mut sorted = order.clone();
        sorted.sort_unstable();
        assert_eq!(
            sorted,
            (0..40_000).collect::<Vec<u32>>(),
            "every triangle, once"
        );
        let o = Vec3::new(0.2, 0.3, 1.0);
        let h = accel.closest_hit(o, -Vec3::Z, f32::INFINITY).expect("hit");
        assert!((h.t - 1.0).abs() < 1e-6);
        assert!(accel.occluded(o, -Vec3::Z, 2.0));
        assert!(accel.closest_hit(o, Vec3::Z, f32::INFINITY).is_none());
    }

    /// Copies of a mesh on top of each other next to distinct triangles: every ray finds the
    /// distance a brute-force loop over all triangles finds.
    #[test]
    fn grouped_copies_trace_like_brute_force() {
        let m = crate::scene::primitives::uv_sphere(6, 12, 1.0);
        let mut tris: Vec<[Vec3; 3]> = Vec::new();
        for _ in 0..30 {
            tris.extend((0..m.triangle_count()).map(|t| m.triangle(t)));
        }
        tris.extend(
            test_mesh()
                .into_iter()
                .map(|t| t.map(|p| p * 0.5 + Vec3::X)),
        );
        let (accel, _) = Accel::build(&tris);
        let r = |k: u32| super::super::sampler::hash(k ^ 0x0bad_cafe) as f32 / u32::MAX as f32;
        let mut hits = 0;
        for i in 0..1500u32 {
            let o = Vec3::new(r(i * 6), r(i * 6 + 1), r(i * 6 + 2)) * 6.0 - 3.0;
            let aim = Vec3::new(
                r(i * 6 + 3) * 2.5 - 1.0,
                r(i * 6 + 4) * 2.0 - 1.0,
                r(i * 6 + 5) * 2.0 - 1.0,
            );
            let d = (aim - o).normalize();
            let frame = RayFrame::new(Vec3A::from(o), Vec3A::from(d));
            let brute = tris
                .iter()
                .filter_map(|t| {
                    super::super::triangle::intersect(&frame, &t.map(Vec3A::from), f32::INFINITY)
                })
                .map(|h| h.t)
                .fold(f32::INFINITY, f32::min);
            match accel.closest_hit(o, d, f32::INFINITY) {
                Some(h) => {
                    hits += 1;
                    assert!(
                        (h.t - brute).abs() <= 1e-5 * brute,
                        "ray {i}: {} vs {brute}",
                        h.t
                    );
                }
                None => assert!(
                    brute.is_infinite(),
                    "ray {i} missed what brute force hit at {brute}"
                ),
            }
        }
        assert!(hits > 300, "{hits}");
    }

    /// A scene small enough for the flat set finds, ray by ray, what the BVH finds: the same
    /// distances and barycentrics for closest hits (the primitive too, except at exact ties on
    /// a shared edge) and the same occlusion, including rays aimed at shared edges and vertices.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn flat_set_traces_like_the_bvh() {
        let m = crate::scene::primitives::uv_sphere(4, 8, 1.0);
        let mut tris: Vec<[Vec3; 3]> = (0..m.triangle_count()).map(|t| m.triangle(t)).collect();
        tris.extend(quad(0.5));
        assert!(tris.len() <= MAX_FLAT_TRIANGLES && tris.len() > 40);
        let (flat, _) = Accel::build(&tris);
        assert_eq!(
            flat.flat.is_some(),
            std::arch::is_x86_feature_detected!("avx")
        );
        let (mut bvh, _) = Accel::build(&tris);
        bvh.flat = None;
        let r = |k: u32| super::super::sampler::hash(k ^ 0x7a3c_11d5) as f32 / u32::MAX as f32;
        let (mut hits, mut occluded) = (0, 0);
        for i in 0..20_000u32 {
            let o = Vec3::new(r(i * 7), r(i * 7 + 1), r(i * 7 + 2)) * 4.0 - 2.0;
            let aim = if i % 4 == 0 {
                // A triangle's edge midpoint or vertex: shared with a neighbour.
                let t = tris[(i as usize / 4) % tris.len()];
                if i % 8 == 0 {
                    (t[0] + t[1]) * 0.5
                } else {
                    t[2]
                }
            } else {
                Vec3::new(r(i * 7 + 3), r(i * 7 + 4), r(i * 7 + 5)) * 2.0 - 1.0
            };
            let d = (aim - o).normalize();
            let t_max = if i % 3 == 0 { 1.5 } else { f32::INFINITY };
            let (a, b) = (flat.closest_hit(o, d, t_max), bvh.closest_hit(o, d, t_max));
            match (a, b) {
                (None, None) => {}
                (Some(a), Some(b)) => {
                    hits += 1;
                    assert_eq!(a.t, b.t, "ray {i}");
                    if a.prim == b.prim {
                        assert_eq!(a.b, b.b, "ray {i}");
                    }
                }
                other => panic!("ray {i}: {other:?}"),
            }
            let occ = flat.occluded(o, d, t_max);
            assert_eq!(occ, bvh.occluded(o, d, t_max), "ray {i}");
            occluded += usize::from(occ);
        }
        assert!(
            hits > 8000 && occluded > 8000,
            "{hits} hits, {occluded} occluded"
        );
    }

    #[test]
    fn empty_scene_misses() {
        let (accel, _) = Accel::build(&[]);
        assert!(
            accel
                .closest_hit(Vec3::ZERO, Vec3::X, f32::INFINITY)
                .is_none()
        );
        assert!(!accel.occluded(Vec3::ZERO, Vec3::X, f32::INFINITY));
    }
}
