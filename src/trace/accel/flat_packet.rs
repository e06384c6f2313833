//! Eight rays from one origin (a pixel's camera rays, a row of pinhole rays) against every
//! triangle of a small scene ([`super::flat`]), with the triangles culled by the packet's
//! frustum first (Reshetov, Soupikov and Hurley, "Multi-Level Ray Tracing Algorithm", 2005, in
//! its simplest form): eight triangles are checked against the packet's four side planes and
//! its origin plane in one go, and only the few that can be hit are tested against the eight
//! rays, nearest first. A packet of eight neighbouring pixels of the Cornell box keeps 2.9 of
//! its 32 triangles on average, and tests 2.3 of them before the rest lie beyond its hits.
//!
//! The planes come from the rays' own shears. In the sheared frame of [`super::triangle`] a ray
//! passes through the points with `x + s·z = 0`, and `x + s·z` is linear in `s`; so a triangle
//! whose vertices all have `x + s·z > 0` at both the smallest and the largest `sx` of the
//! packet lies on one side of every ray (likewise `< 0`, and for `y`). A triangle is dropped
//! only when such a test clears it by a margin thousands of times any rounding in it or in the
//! watertight test. The survivors run the same [`woop8`] test as single rays do, so the
//! distances found are the single-ray ones bit for bit; only between triangles hit at exactly
//! the same distance (a shared edge) may a packet name the other one; occlusion is the
//! single-ray answer exactly. (The watertight test's
//! own rounding can accept a ray that passes beside a triangle smaller than about an ulp of its
//! distance from the ray; such a sliver a packet may cull where a single ray reports it.)
//!
//! The side planes are evaluated with fused multiply-adds (a conservative test needs no
//! particular rounding), so this path needs FMA besides AVX.

use glam::{Vec3, Vec3A};

use super::flat::{Block8, FlatSet, MAX_FLAT_TRIANGLES};
use super::hit::Hit;
use super::packet::{directions, shared_dominant_axis};
use super::woop8::{Hits8, woop8};
use crate::trace::simd::{F8, M8};

/// The margin by which the frustum test must clear a triangle, relative to the largest
/// coordinate magnitude involved (2⁻¹¹: thousands of ulps, and a small fraction of a pixel's
/// footprint for a camera at the scene's size).
const MARGIN: f32 = 1.0 / 2048.0;

impl FlatSet {
    /// The closest hit of each world-space ray within `(0, t_max)`, with world distances, into
    /// `hits`; `scale` is the BVH frame's. False (and `hits` untouched) unless all eight rays
    /// start at the same point and share the dominant axis of their direction and its sign.
    ///
    /// # Safety
    /// The CPU must support AVX and FMA.
    #[target_feature(enable = "avx,fma")]
    pub unsafe fn closest8(
        &self,
        rays: &[(Vec3, Vec3); 8],
        scale: f32,
        t_max: f32,
        hits: &mut [Option<Hit>; 8],
    ) -> bool {
        let Some(found) = self.packet::<false>(rays, scale, t_max) else {
            return false;
        };
        let (t, prim, b) = found.lanes(1.0 / scale);
        for (l, hit) in hits.iter_mut().enumerate() {
            *hit = (found.mask & (1 << l) != 0).then(|| Hit {
                prim: prim[l],
                t: t[l],
                b: [b[0][l], b[1][l], b[2][l]],
            });
        }
        true
    }

    /// The world-space rays that hit anything within `(0, t_max)`, as a bit mask (bit `i` for
    /// ray `i`); `None` where [`Self::closest8`] returns false.
    ///
    /// # Safety
    /// The CPU must support AVX and FMA.
    #[target_feature(enable = "avx,fma")]
    pub unsafe fn occluded8(&self, rays: &[(Vec3, Vec3); 8], scale: f32, t_max: f32) -> Option<u8> {
        self.packet::<true>(rays, scale, t_max)
            .map(|found| found.mask as u8)
    }

    /// The frustum of eight rays from one origin and what its walk finds (any hit with `ANY`).
    #[inline]
    #[target_feature(enable = "avx,fma")]
    fn packet<const ANY: bool>(
        &self,
        rays: &[(Vec3, Vec3); 8],
        scale: f32,
        t_max: f32,
    ) -> Option<Found> {
        let o0 = rays[0].0.to_array().map(f32::to_bits);
        if rays
            .iter()
            .any(|(o, _)| o.to_array().map(f32::to_bits) != o0)
        {
            return None;
        }
        let d = directions(rays);
        let origin = Vec3A::from(rays[0].0 * scale);
        let t_max = F8::splat(t_max * scale);
        match shared_dominant_axis(d)? {
            0 => trace::<0, ANY>(self, origin, d, t_max),
            1 => trace::<1, ANY>(self, origin, d, t_max),
            _ => trace::<2, ANY>(self, origin, d, t_max),
        }
    }
}

/// Eight rays from one origin in the BVH frame, with the bounds of their shears.
struct Frustum {
    /// The origin, in the rays' axis order (`kx`, `ky`, `kz`).
    o: [F8; 3],
    /// Each lane's `sx`, `sy`, `sz` as `RayFrame::new` computes them.
    s: [F8; 3],
    /// The least and greatest `sx`, and `sy`.
    bounds: [(F8, F8); 2],
    /// 1 where the rays run towards `+kz`, −1 towards `-kz`.
    forward: F8,
    margin: f32,
}

impl Frustum {
    /// The frustum of rays from `origin` along `d` whose dominant axis is `KZ`; `None` where
    /// their directions along it differ in sign or a shear is not finite (a zero direction).
    #[inline]
    #[target_feature(enable = "avx,fma")]
    fn new<const KZ: usize>(set: &FlatSet, origin: Vec3A, d: [F8; 3]) -> Option<Self> {
        let axes = [(KZ + 1) % 3, (KZ + 2) % 3, KZ];
        let sz = F8::splat(1.0).div(d[KZ]);
        let s = [d[axes[0]].neg().mul(sz), d[axes[1]].neg().mul(sz), sz];
        let finite = s[0].is_finite().and(s[1].is_finite()).and(s[2].is_finite());
        let negative = sz.lt(F8::splat(0.0)).bits();
        if finite.bits() != 0xff || (negative != 0 && negative != 0xff) {
            return None;
        }
        let bounds = [0, 1].map(|a| (s[a].min_lane(), s[a].max_lane()));
        // |x + s·z| ≤ (1 + |s|)·(|v| + |o|) bounds every quantity of the tests.
        let size = set.max_abs() + origin.abs().max_element();
        let s_max = bounds
            .iter()
            .fold(0.0f32, |m, &(lo, hi)| m.max(-lo).max(hi));
        Some(Self {
            o: axes.map(|a| F8::splat(origin[a])),
            s,
            bounds: bounds.map(|(lo, hi)| (F8::splat(lo), F8::splat(hi))),
            forward: F8::splat(if negative != 0 { -1.0 } else { 1.0 }),
            margin: MARGIN * size * (1.0 + s_max),
        })
    }

    /// The lanes of `block` that some ray may hit, and for each the distance along the rays'
    /// dominant direction of its nearest vertex from the origin.
    #[inline]
    #[target_feature(enable = "avx,fma")]
    fn survivors<const KZ: usize>(&self, block: &Block8) -> (u32, F8) {
        let axes = [(KZ + 1) % 3, (KZ + 2) % 3, KZ];
        let margin = F8::splat(self.margin);
        let q = |i: usize, a: usize| F8::from_array(block.v[i][axes[a]]).sub(self.o[a]);
        let z = [q(0, 2), q(1, 2), q(2, 2)];
        let ahead = z.map(|zi| zi.mul(self.forward));
        // Triangles wholly behind the origin, or wholly to one side of every ray.
        let mut culled = ahead[0].max(ahead[1]).max(ahead[2]).lt(margin.neg());
        for (a, &(lo, hi)) in self.bounds.iter().enumerate() {
            let mut least = F8::splat(f32::INFINITY);
            let mut most = F8::splat(f32::NEG_INFINITY);
            for (i, zi) in z.iter().enumerate() {
                let x = q(i, a);
                let (at_lo, at_hi) = (lo.mul_add(*zi, x), hi.mul_add(*zi, x));
                least = least.min(at_lo).min(at_hi);
                most = most.max(at_lo).max(at_hi);
            }
            culled = culled.or(least.gt(margin)).or(most.lt(margin.neg()));
        }
        let nearest = ahead[0].min(ahead[1]).min(ahead[2]);
        (!culled.bits() & 0xff, nearest)
    }
}

/// The hits found: lanes of `mask`, with distances (BVH frame), triangles and barycentrics.
struct Found {
    mask: u32,
    t: F8,
    prim: F8,
    b: [F8; 3],
}

impl Found {
    /// Distances scaled by `inv_scale` (to world units), triangles, barycentrics.
    #[inline]
    #[target_feature(enable = "avx")]
    fn lanes(&self, inv_scale: f32) -> ([f32; 8], [u32; 8], [[f32; 8]; 3]) {
        (
            self.t.mul(F8::splat(inv_scale)).to_array(),
            self.prim.to_array().map(f32::to_bits),
            self.b.map(|v| v.to_array()),
        )
    }
}

/// The rays' frustum for dominant axis `KZ`, and their closest hits (any hits with `ANY`);
/// `None` where they share no frustum.
#[inline]
#[target_feature(enable = "avx,fma")]
fn trace<const KZ: usize, const ANY: bool>(
    set: &FlatSet,
    origin: Vec3A,
    d: [F8; 3],
    t_max: F8,
) -> Option<Found> {
    let frustum = Frustum::new::<KZ>(set, origin, d)?;
    Some(if ANY {
        walk_any::<KZ>(set, &frustum, t_max)
    } else {
        walk::<KZ>(set, &frustum, t_max)
    })
}

/// The rays' first hits, in whatever order: any hit answers, so the triangles the frustum
/// keeps are tested as they are found, in the set's order (largest first: most rays hit one
/// of those), with no sort, and the blocks after the one where the last lane hit are never
/// culled. A lane that hits gets a negative `t_max`, which no triangle passes.
#[inline]
#[target_feature(enable = "avx,fma")]
fn walk_any<const KZ: usize>(set: &FlatSet, frustum: &Frustum, t_max: F8) -> Found {
    let axes = [(KZ + 1) % 3, (KZ + 2) % 3, KZ];
    let mut tmax = t_max;
    let mut found = M8::none();
    'blocks: for block in set.blocks() {
        let (mut live, _) = frustum.survivors::<KZ>(block);
        while live != 0 {
            let lane = live.trailing_zeros() as usize;
            live &= live - 1;
            // Padding repeats the last triangle.
            if lane > 0 && block.prim[lane] == block.prim[lane - 1] {
                continue;
            }
            let vertex = |i: usize, a: usize| F8::splat(block.v[i][axes[a]][lane]);
            let Some(Hits8 { mask: hit, .. }) = woop8!(vertex, frustum.o, frustum.s, tmax) else {
                continue;
            };
            found = found.or(hit);
            if found.bits() == 0xff {
                break 'blocks;
            }
            tmax = tmax.blend(F8::splat(-1.0), hit);
        }
    }
    let zero = F8::splat(0.0);
    Found {
        mask: found.bits(),
        t: tmax,
        prim: zero,
        b: [zero; 3],
    }
}

/// The triangles the frustum keeps, nearest first, against the rays, until the rest lie beyond
/// every lane's nearest hit.
#[inline]
#[target_feature(enable = "avx,fma")]
fn walk<const KZ: usize>(set: &FlatSet, frustum: &Frustum, t_max: F8) -> Found {
    let axes = [(KZ + 1) % 3, (KZ + 2) % 3, KZ];
    // The surviving triangles as keys (nearest vertex as an order-preserving integer, then
    // index), sorted by insertion: there are a few.
    let mut near = [0u64; MAX_FLAT_TRIANGLES];
    let mut kept = 0;
    for (index, block) in set.blocks().iter().enumerate() {
        let (mut live, nearest) = frustum.survivors::<KZ>(block);
        if live == 0 {
            continue;
        }
        let nearest = nearest.to_array();
        while live != 0 {
            let lane = live.trailing_zeros() as usize;
            live &= live - 1;
            // Padding repeats the last triangle.
            if lane > 0 && block.prim[lane] == block.prim[lane - 1] {
                continue;
            }
            let key = (ordered_bits(nearest[lane]) as u64) << 32 | (index * 8 + lane) as u64;
            let mut at = kept;
            while at > 0 && near[at - 1] > key {
                near[at] = near[at - 1];
                at -= 1;
            }
            near[at] = key;
            kept += 1;
        }
    }

    // A hit at distance t lies at t/|sz| ≥ its triangle's nearest vertex along the axis; once
    // that bound passes every lane's nearest hit, so do the remaining triangles'.
    let sz_least = frustum.s[2].abs().min_lane();
    let mut tmax = t_max;
    let mut beyond = tmax.max_lane();
    let mut found = M8::none();
    let mut prim = F8::splat(0.0);
    let mut bary = [F8::splat(0.0); 3];
    for &key in &near[..kept] {
        let z = from_ordered_bits((key >> 32) as u32);
        if (z - frustum.margin) * sz_least > beyond {
            break;
        }
        let (block, lane) = (&set.blocks()[(key as u32 / 8) as usize], key as usize % 8);
        let vertex = |i: usize, a: usize| F8::splat(block.v[i][axes[a]][lane]);
        let Some(Hits8 {
            mask: hit,
            t,
            e,
            inv_det,
        }) = woop8!(vertex, frustum.o, frustum.s, tmax)
        else {
            continue;
        };
        found = found.or(hit);
        tmax = tmax.blend(t, hit);
        beyond = tmax.max_lane();
        prim = prim.blend(F8::splat(f32::from_bits(block.prim[lane])), hit);
        for (b, e) in bary.iter_mut().zip(e) {
            *b = b.blend(e.mul(inv_det), hit);
        }
    }
    Found {
        mask: found.bits(),
        t: tmax,
        prim,
        b: bary,
    }
}

/// `x`'s bits as an integer that orders like `x` (finite values and infinities).
fn ordered_bits(x: f32) -> u32 {
    let b = x.to_bits();
    if b >> 31 == 1 { !b } else { b | 1 << 31 }
}

fn from_ordered_bits(b: u32) -> f32 {
    f32::from_bits(if b >> 31 == 1 { b & !(1 << 31) } else { !b })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trace::accel::triangle::RayFrame;

    fn supported() -> bool {
        let ok = is_x86_feature_detected!("avx") && is_x86_feature_detected!("fma");
        if !ok {
            eprintln!("skipped: the CPU lacks AVX or FMA, and this path with it");
        }
        ok
    }

    fn hash(k: u32) -> f32 {
        crate::trace::sampler::hash(k ^ 0x2545_f491) as f32 / u32::MAX as f32
    }

    /// A closed box of two-triangle walls, a few small and thin triangles inside, and eight
    /// long slivers; all times `scale`.
    fn scene(scale: f32) -> Vec<[Vec3A; 3]> {
        let mut tris = Vec::new();
        let p = |x: f32, y: f32, z: f32| Vec3A::new(x, y, z) * scale;
        for axis in 0..3 {
            for side in [-1.0f32, 1.0] {
                let at = |u: f32, v: f32| {
                    let mut c = [0.0; 3];
                    c[axis] = side;
                    c[(axis + 1) % 3] = u;
                    c[(axis + 2) % 3] = v;
                    p(c[0], c[1], c[2])
                };
                tris.push([at(-1.0, -1.0), at(1.0, -1.0), at(1.0, 1.0)]);
                tris.push([at(-1.0, -1.0), at(1.0, 1.0), at(-1.0, 1.0)]);
            }
        }
        for k in 0..20u32 {
            let c = Vec3A::new(hash(k * 9), hash(k * 9 + 1), hash(k * 9 + 2)) * 1.6 - 0.8;
            let size = if k % 4 == 0 { 1e-3 } else { 0.2 };
            let a = Vec3A::new(hash(k * 9 + 3), hash(k * 9 + 4), hash(k * 9 + 5)) - 0.5;
            let b = Vec3A::new(hash(k * 9 + 6), hash(k * 9 + 7), hash(k * 9 + 8)) - 0.5;
            let b = if k % 5 == 0 { a * 0.5 + b * 1e-4 } else { b };
            tris.push([c, c + a * size, c + b * size].map(|v| v * scale));
        }
        tris
    }

    /// Packets from `origin` aimed at the vertices and edge points of the scene's triangles
    /// and at points one ulp beside them, so that frustum sides pass through vertices.
    fn packets(tris: &[[Vec3A; 3]], origin: Vec3A) -> Vec<[(Vec3, Vec3); 8]> {
        let mut out = Vec::new();
        for (i, t) in tris.iter().enumerate() {
            let targets: [Vec3A; 8] = std::array::from_fn(|l| {
                let [a, b, c] = *t;
                let w = hash((i * 8 + l) as u32);
                let p = match l % 4 {
                    0 => a,
                    1 => a + (b - a) * w,
                    2 => b + (c - b) * w,
                    _ => (a + b + c) / 3.0,
                };
                if l >= 4 {
                    Vec3A::from_array(p.to_array().map(|x| x.next_up()))
                } else {
                    p
                }
            });
            out.push(targets.map(|p| (Vec3::from(origin), Vec3::from((p - origin).normalize()))));
            // The same packet spread wider: lanes towards other triangles' vertices.
            out.push(std::array::from_fn(|l| {
                let p = tris[(i + l * 7) % tris.len()][l % 3];
                (Vec3::from(origin), Vec3::from((p - origin).normalize()))
            }));
        }
        out
    }

    /// Closest hits and occlusion of packets against single rays, bit for bit.
    #[test]
    fn packets_find_what_single_rays_find() {
        if !supported() {
            return;
        }
        let (mut traced, mut hits) = (0, 0);
        for scale in [1e-4f32, 1.0, 3e5] {
            let tris = scene(scale);
            let set = FlatSet::new(&tris);
            // Inside the box, in a corner, on a wall, and far outside it.
            let origins = [
                Vec3A::new(0.1, -0.2, 0.3),
                Vec3A::splat(0.999),
                Vec3A::new(0.2, 0.3, -1.0),
                Vec3A::new(40.0, -30.0, 90.0),
            ];
            for origin in origins.map(|o| o * scale) {
                for packet in packets(&tris, origin) {
                    for t_max in [f32::INFINITY, 1.3 * scale] {
                        let mut got = [None; 8];
                        // SAFETY: `supported` checked AVX and FMA.
                        if !unsafe { set.closest8(&packet, 1.0, t_max, &mut got) } {
                            continue;
                        }
                        traced += 1;
                        // SAFETY: as above.
                        let occluded = unsafe { set.occluded8(&packet, 1.0, t_max) }
                            .expect("the packet closest8 took");
                        for (l, &(o, d)) in packet.iter().enumerate() {
                            let frame = RayFrame::new(Vec3A::from(o), Vec3A::from(d));
                            // SAFETY: as above.
                            let want = unsafe { set.closest(&frame, t_max) };
                            assert_eq!(
                                occluded & (1 << l) != 0,
                                // SAFETY: as above.
                                unsafe { set.any(&frame, t_max) },
                                "scale {scale}, origin {origin}, lane {l}: occlusion"
                            );
                            assert_eq!(
                                want.map(|h| h.t.to_bits()),
                                got[l].map(|h| h.t.to_bits()),
                                "scale {scale}, origin {origin}, lane {l}: {want:?} {:?}",
                                got[l]
                            );
                            if let (Some(w), Some(g)) = (want, got[l]) {
                                hits += 1;
                                if w.prim == g.prim {
                                    assert_eq!(w.b, g.b);
                                }
                            }
                        }
                    }
                }
            }
        }
        // Most packets share a dominant axis and sign; some lanes go out through gaps.
        assert!(traced > 600, "{traced} packets");
        assert!(hits > traced * 4, "{hits} hits in {traced} packets");
    }

    #[test]
    fn a_narrow_frustum_keeps_only_the_triangles_it_meets() {
        if !supported() {
            return;
        }
        // Eight triangles in a row across x at z = -5, and one copy of the third behind the
        // origin; a packet aimed at the third.
        let tri = |x: f32, z: f32| {
            [
                Vec3A::new(x - 0.3, -0.3, z),
                Vec3A::new(x + 0.3, -0.3, z),
                Vec3A::new(x, 0.3, z),
            ]
        };
        let mut tris: Vec<_> = (0..8).map(|i| tri(i as f32 - 4.0, -5.0)).collect();
        tris.push(tri(-2.0, 5.0));
        // `FlatSet::new` sorts by area, and all are equal: check by primitive index.
        let set = FlatSet::new(&tris);
        let aim = Vec3A::new(-2.0, 0.0, -5.0);
        let packet: [(Vec3, Vec3); 8] = std::array::from_fn(|l| {
            let p = aim + Vec3A::new(l as f32 * 0.01 - 0.04, l as f32 * 0.005, 0.0);
            (Vec3::ZERO, Vec3::from(p.normalize()))
        });
        // SAFETY: `supported` checked AVX and FMA.
        let kept: Vec<u32> = unsafe {
            let d = [0, 1, 2].map(|a| F8::from_array(packet.map(|(_, d)| d[a])));
            let frustum = Frustum::new::<2>(&set, Vec3A::ZERO, d).expect("one frustum");
            set.blocks()
                .iter()
                .flat_map(|b| {
                    let (live, _) = frustum.survivors::<2>(b);
                    (0..8)
                        .filter(move |l| live & (1 << l) != 0)
                        .map(|l| b.prim[l])
                })
                .collect()
        };
        let mut kept = kept;
        kept.sort();
        kept.dedup();
        assert_eq!(kept, vec![2]);
        let mut hits = [None; 8];
        // SAFETY: as above.
        assert!(unsafe { set.closest8(&packet, 1.0, f32::INFINITY, &mut hits) });
        assert!(hits.iter().all(|h| h.is_some_and(|h| h.prim == 2)));
    }

    #[test]
    fn packets_without_one_frustum_are_left_to_the_caller() {
        if !supported() {
            return;
        }
        let set = FlatSet::new(&scene(1.0));
        let base: [(Vec3, Vec3); 8] = std::array::from_fn(|l| {
            (
                Vec3::ZERO,
                Vec3::new(l as f32 * 0.01, 0.1, -1.0).normalize(),
            )
        });
        let mut other_origin = base;
        other_origin[3].0 = Vec3::new(0.0, 0.0, 1e-7);
        let mut other_axis = base;
        other_axis[5].1 = Vec3::X;
        let mut other_sign = base;
        other_sign[1].1 = Vec3::Z;
        let mut zero = base;
        zero[7].1 = Vec3::ZERO;
        let mut nan = base;
        nan[0].1 = Vec3::new(f32::NAN, 0.0, -1.0);
        let mut hits = [None; 8];
        // SAFETY: `supported` checked AVX and FMA.
        unsafe {
            assert!(set.closest8(&base, 1.0, f32::INFINITY, &mut hits));
            for p in [other_origin, other_axis, other_sign, zero, nan] {
                let mut untouched = [None; 8];
                assert!(!set.closest8(&p, 1.0, f32::INFINITY, &mut untouched));
                assert!(untouched.iter().all(Option::is_none));
            }
        }
    }
}
