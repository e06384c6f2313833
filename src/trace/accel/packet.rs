//! Ray packets: eight rays that share a dominant axis traced together, one ray per AVX lane
//! (Wald et al., "Interactive Rendering with Coherent Ray Tracing", 2001, on the 8-wide BVH of
//! [`super::wide`]). Coherent rays, such as a pixel's camera rays, visit nearly the same nodes
//! and triangles, so one node or triangle test serves eight rays, and the branches that a
//! single-ray traversal mispredicts are taken once per packet.
//!
//! A node is tested once for the whole packet: the bounds of its rays against all eight child
//! boxes ([`super::packet_frustum`]), which enters every child that some ray's own slab test of
//! [`super::node`] enters (and, for a coherent packet, few others). In a leaf every lane runs
//! the watertight test of [`super::triangle`], operation for operation, so a ray outside the
//! leaf's box just misses its triangles, and a packet finds the same closest distance as eight
//! single rays; only between triangles hit at exactly the same distance (a shared edge) may it
//! name the other one. The occlusion query walks the same way and drops each ray at its first
//! hit.

use glam::Vec3;

use super::hit::Hit;
use super::packet_frustum::Frustum;
use super::stack::{Entered, Entry, Stack};
use super::wide::{LEAF, WideBvh, leaf_lanes};
use super::woop8::{Hits8, woop8};
use crate::trace::simd::F8;

/// Eight rays in the BVH's frame, lane `i` of each array belonging to ray `i`; all share the
/// dominant axis `KZ` of their [`super::triangle::RayFrame`]s, whose shear is `shear`.
pub struct Packet {
    pub origin: [[f32; 8]; 3],
    pub inv_dir: [[f32; 8]; 3],
    /// `sx`, `sy`, `sz` of each ray's frame.
    pub shear: [[f32; 8]; 3],
    pub t_max: [f32; 8],
}

/// Eight world-space rays as a packet in the BVH frame (`scale`), with their shared dominant
/// axis; `None` where they do not share one. Each lane holds what [`super::triangle::RayFrame`]
/// and the single-ray node test compute for its ray, operation for operation, eight at a time.
///
/// # Safety
/// The CPU must support AVX.
#[target_feature(enable = "avx")]
pub unsafe fn prepare(rays: &[(Vec3, Vec3); 8], scale: f32, t_max: f32) -> Option<(usize, Packet)> {
    let d = directions(rays);
    let kz = shared_dominant_axis(d)?;
    let (kx, ky) = ((kz + 1) % 3, (kz + 2) % 3);
    // One division for the shear, as `RayFrame::new`.
    let sz = F8::splat(1.0).div(d[kz]);
    // A finite, nonzero inverse with the sign of the component (also for -0.0).
    let inv = d.map(|c| c.sign_one().div(c.abs().max(F8::splat(1e-20))).to_array());
    let scale8 = F8::splat(scale);
    let origin = [0, 1, 2].map(|a| {
        F8::from_array(rays.map(|(o, _)| o[a]))
            .mul(scale8)
            .to_array()
    });
    Some((
        kz,
        Packet {
            origin,
            inv_dir: inv,
            shear: [d[kx].neg().mul(sz), d[ky].neg().mul(sz), sz].map(|v| v.to_array()),
            t_max: [t_max * scale; 8],
        },
    ))
}

/// The directions of eight rays, one lane per ray.
#[inline]
#[target_feature(enable = "avx")]
pub fn directions(rays: &[(Vec3, Vec3); 8]) -> [F8; 3] {
    [0, 1, 2].map(|a| F8::from_array(rays.map(|(_, d)| d[a])))
}

/// The dominant axis of the directions `d`, as `RayFrame::new` chooses it lane by lane, where
/// all eight lanes share it.
#[inline]
#[target_feature(enable = "avx")]
pub fn shared_dominant_axis(d: [F8; 3]) -> Option<usize> {
    let [ax, ay, az] = d.map(|v| v.abs());
    let x_over_y = ax.gt(ay);
    let x = x_over_y.and(ax.gt(az));
    let y = ay.gt(az).and_not(x_over_y);
    match (x.bits(), y.bits()) {
        (0xff, _) => Some(0),
        (_, 0xff) => Some(1),
        (0, 0) => Some(2),
        _ => None,
    }
}

struct Lanes {
    o: [F8; 3],
    inv: [F8; 3],
    s: [F8; 3],
}

/// The closest hit of each ray of the packet within `(0, t_max)`.
///
/// # Safety
/// The CPU must support AVX.
#[target_feature(enable = "avx")]
pub unsafe fn closest<const KZ: usize>(bvh: &WideBvh, p: &Packet) -> [Option<Hit>; 8] {
    let found = walk::<KZ, false>(bvh, p);
    let t = found.t.to_array();
    std::array::from_fn(|l| {
        (found.mask & (1 << l) != 0).then(|| Hit {
            prim: found.prim[l],
            t: t[l],
            b: found.bary[l],
        })
    })
}

/// The rays of the packet that hit anything within `(0, t_max)`, as a bit mask (bit `i` for
/// ray `i`). A ray stops at its first hit, and the packet once all eight have one.
///
/// # Safety
/// The CPU must support AVX.
#[target_feature(enable = "avx")]
pub unsafe fn occluded<const KZ: usize>(bvh: &WideBvh, p: &Packet) -> u8 {
    walk::<KZ, true>(bvh, p).mask
}

/// What a walk found: the lanes that hit, and (unless it looked for any hit) their distances,
/// triangles and barycentrics.
struct Found {
    mask: u8,
    t: F8,
    prim: [u32; 8],
    bary: [[f32; 3]; 8],
}

/// The walk of both queries. With `ANY`, a lane that hits gets a negative `t_max`, which no box
/// and no triangle passes, so it drops out of every later test.
#[inline]
#[target_feature(enable = "avx")]
fn walk<const KZ: usize, const ANY: bool>(bvh: &WideBvh, p: &Packet) -> Found {
    let r = Lanes {
        o: p.origin.map(|a| F8::from_array(a)),
        inv: p.inv_dir.map(|a| F8::from_array(a)),
        s: p.shear.map(|a| F8::from_array(a)),
    };
    let axes = [(KZ + 1) % 3, (KZ + 2) % 3, KZ];
    // The origin in the ray frame's axis order, as the triangle test takes it.
    let o_frame = axes.map(|a| r.o[a]);
    let mut tmax = F8::from_array(p.t_max);
    let mut tmax_max = p.t_max.iter().fold(f32::NEG_INFINITY, |a, &b| a.max(b));
    let mut mask = 0u8;
    let mut prim = [u32::MAX; 8];
    let mut bary = [[0.0f32; 3]; 8];
    let done = F8::splat(-1.0);
    let frustum = Frustum::of(&r.o, &r.inv);
    let mut stack = Stack::new();
    let mut current = 0u32;
    loop {
        if current & LEAF == 0 {
            let node = &bvh.nodes[current as usize];
            let (mut enters, t_in) = frustum.enters(node, tmax_max);
            if enters != 0 {
                let t_in = t_in.to_array();
                let mut entered = Entered::new();
                while enters != 0 {
                    let c = enters.trailing_zeros() as usize;
                    enters &= enters - 1;
                    entered.insert(Entry {
                        child: node.child[c],
                        t: t_in[c],
                    });
                }
                if let Some(nearest) = entered.visit_nearest(&mut stack) {
                    current = nearest;
                    continue;
                }
            }
        } else {
            let (index, mut lanes) = leaf_lanes(current);
            let block = &bvh.blocks[index];
            while lanes != 0 {
                let lane = lanes.trailing_zeros() as usize;
                lanes &= lanes - 1;
                // The test expanded here: as a function it returned through memory.
                let vertex = |i: usize, a: usize| F8::splat(block.v[i][axes[a]][lane]);
                let Some(Hits8 {
                    mask: hit,
                    t,
                    e,
                    inv_det,
                }) = woop8!(vertex, o_frame, r.s, tmax)
                else {
                    continue;
                };
                mask |= hit.bits() as u8;
                if ANY {
                    if mask == u8::MAX {
                        return Found {
                            mask,
                            t: tmax,
                            prim,
                            bary,
                        };
                    }
                    tmax = tmax.blend(done, hit);
                } else {
                    tmax = tmax.blend(t, hit);
                    let (e, inv_det) = (e.map(|a| a.to_array()), inv_det.to_array());
                    let mut m = hit.bits();
                    while m != 0 {
                        let l = m.trailing_zeros() as usize;
                        m &= m - 1;
                        prim[l] = bvh.first_prim[index] + lane as u32;
                        bary[l] = [
                            e[0][l] * inv_det[l],
                            e[1][l] * inv_det[l],
                            e[2][l] * inv_det[l],
                        ];
                    }
                }
                tmax_max = tmax.max_lane();
            }
        }
        let Some(child) = stack.pop_within(tmax_max) else {
            return Found {
                mask,
                t: tmax,
                prim,
                bary,
            };
        };
        current = child;
    }
}
