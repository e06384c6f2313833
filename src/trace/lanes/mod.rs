//! Eight camera paths of one pixel at once, one per AVX2 lane, for scenes where every surface is
//! Lambertian and every light is an emissive triangle (the Cornell box's case, and most
//! global-illumination test scenes).
//!
//! It is the scalar integrator ([`Integrator::trace_from`]) written for lanes: the same random
//! numbers ([`Sampler8`] draws exactly what the scalar sampler draws), the same operations in
//! the same order, so a lane's path is the scalar path up to the rare rounding difference that
//! flips a branch. Rays are still traced one at a time (through [`Geometry`]'s queries, so
//! cut-outs' holes are skipped as in the scalar path); what runs eight-wide is everything
//! around them (hit points, normals, emission and MIS weights, light samples, the BSDF sample,
//! throughput and Russian roulette), which took about two thirds of a path's time.

use std::f32::consts::FRAC_1_PI;
use std::mem::{offset_of, size_of};

use glam::Vec3;

mod kernels;
mod sampler8;

use kernels::{cosine_hemisphere8, offset_ray_origin8, pick8, power_heuristic8};

use super::accel::Hit;
use super::accel::triangle::gamma;
use super::geometry::{Geometry, Triangle};
use super::integrator::{Integrator, PathSample, RR_DEPTH, SHADOW_EPSILON};
use super::lights::Lights;
use super::simd::{F8, M8, U8, V3};
pub use sampler8::Sampler8;

/// What the lanes need beyond the scalar integrator's data, built once per render.
pub struct LaneScene {
    /// Per object: front `K_d`, back `K_d`, front emission, back emission (12 floats).
    faces: Vec<f32>,
    any_smooth: bool,
}

const FACE_FLOATS: u32 = 12;
/// Up to this many emissive triangles the lanes choose one by comparing against every
/// cumulative weight; beyond, each lane searches the distribution on its own.
const MAX_LANE_PICK: usize = 16;
const TRI_FLOATS: u32 = (size_of::<Triangle>() / 4) as u32;
const TRI_P: u32 = (offset_of!(Triangle, p) / 4) as u32;
const TRI_N: u32 = (offset_of!(Triangle, n) / 4) as u32;
const TRI_NG: u32 = (offset_of!(Triangle, ng) / 4) as u32;
const TRI_OBJECT: u32 = (offset_of!(Triangle, object) / 4) as u32;

impl LaneScene {
    /// `None` unless the CPU has AVX2 and the scene is one the lanes render exactly as the
    /// scalar integrator: no specular lobe, no delta light, no ambient terms, lighting on.
    pub fn new(
        geo: &Geometry,
        lights: &Lights,
        keep_ambient: bool,
        lighting: bool,
    ) -> Option<Self> {
        let suitable = std::arch::is_x86_feature_detected!("avx2")
            && lights.delta.is_empty()
            && !keep_ambient
            && lighting
            && !geo.tris.is_empty()
            && geo.textures.is_none()
            && geo.emission.is_none()
            // The lanes take an emitter's radiance from its faces, which know no holes; rays
            // go through `Geometry`'s queries, which do.
            && geo.cutouts.as_ref().is_none_or(|c| {
                geo.faces.iter().enumerate().all(|(i, f)| {
                    !c.cuts(i as u32) || (f.emit_front == Vec3::ZERO && f.emit_back == Vec3::ZERO)
                })
            })
            && geo.colors.is_none()
            // Gather indices are `i32`.
            && geo.tris.len() < (i32::MAX as u32 / TRI_FLOATS) as usize
            && geo.faces.len() < (i32::MAX as u32 / FACE_FLOATS) as usize
            && geo
                .faces
                .iter()
                .all(|f| !f.front.has_specular() && !f.back.has_specular());
        suitable.then(|| Self {
            faces: geo
                .faces
                .iter()
                .flat_map(|f| {
                    [f.front.kd, f.back.kd, f.emit_front, f.emit_back]
                        .into_iter()
                        .flat_map(|v| v.to_array())
                })
                .collect(),
            any_smooth: geo.tris.iter().any(|t| t.smooth),
        })
    }
}

/// One hit in every lane (zeros where a lane has none).
struct LaneHits {
    mask: M8,
    prim: U8,
    t: F8,
    b: [F8; 3],
}

#[inline]
#[target_feature(enable = "avx2")]
fn hits8(hits: &[Option<Hit>; 8]) -> LaneHits {
    let mut bits = 0;
    let (mut prim, mut t, mut b) = ([0u32; 8], [0f32; 8], [[0f32; 8]; 3]);
    for (k, h) in hits.iter().enumerate() {
        if let Some(h) = h {
            bits |= 1 << k;
            prim[k] = h.prim;
            t[k] = h.t;
            for (j, bj) in b.iter_mut().enumerate() {
                bj[k] = h.b[j];
            }
        }
    }
    LaneHits {
        mask: M8::from_bits(bits),
        prim: U8::from_array(prim),
        t: F8::from_array(t),
        b: [
            F8::from_array(b[0]),
            F8::from_array(b[1]),
            F8::from_array(b[2]),
        ],
    }
}

/// Set bits of `m`, lane by lane.
fn lanes_of(m: M8, mut f: impl FnMut(usize)) {
    // SAFETY: only called from functions compiled for AVX2.
    let mut bits = unsafe { m.bits() };
    while bits != 0 {
        f(bits.trailing_zeros() as usize);
        bits &= bits - 1;
    }
}

/// Vertices, geometric normal and object of triangles `prim` of `tris`.
///
/// Panics unless every lane of `prim` indexes `tris` and every object is below `objects`:
/// a bad index would read out of bounds, here or where the object's faces are gathered.
#[inline]
#[target_feature(enable = "avx2")]
fn gather_triangle(tris: &[Triangle], objects: usize, prim: U8) -> ([V3; 3], V3, U8) {
    assert!(
        prim.all_below(tris.len() as u32),
        "triangle index out of range"
    );
    let base = tris.as_ptr().cast::<f32>();
    let at = prim.wrapping_mul(U8::splat(TRI_FLOATS));
    let field = |offset: u32| at.wrapping_add(U8::splat(offset));
    // SAFETY: every lane indexes `tris` (checked above), and the offsets are fields of a
    // `Triangle`.
    let (p, ng, object) = unsafe {
        (
            [
                V3::gather(base, field(TRI_P)),
                V3::gather(base, field(TRI_P + 3)),
                V3::gather(base, field(TRI_P + 6)),
            ],
            V3::gather(base, field(TRI_NG)),
            U8::gather(base.cast(), field(TRI_OBJECT)),
        )
    };
    assert!(
        object.all_below(objects as u32),
        "object index out of range"
    );
    (p, ng, object)
}

/// Traces the eight camera paths whose rays are `rays` and whose first hits are known; the
/// sampler has given the pixel positions.
#[target_feature(enable = "avx2")]
pub fn trace8(
    integ: &Integrator,
    lanes: &LaneScene,
    rays: &[(Vec3, Vec3); 8],
    first: &[Option<Hit>; 8],
    sampler: &mut Sampler8,
) -> [PathSample; 8] {
    let (geo, lights) = (integ.geo, integ.lights);
    let tris = geo.tris.as_ptr().cast::<f32>();
    let faces = lanes.faces.as_ptr();
    let area_pdf = lights.area_pdf_table();
    let (zero, one) = (F8::splat(0.0), F8::splat(1.0));
    let mut out = [PathSample::default(); 8];
    let mut o = V3::from_lanes(rays.map(|r| r.0));
    let mut d = V3::from_lanes(rays.map(|r| r.1));
    let mut hits = *first;
    let mut alive = M8::all();
    let mut beta = V3::splat(Vec3::ONE);
    let mut prev_pdf = zero;
    let mut radiance = V3::splat(Vec3::ZERO);
    let mut direct = radiance;
    let mut rays = U8::splat(0);
    let mut depth = 1;
    loop {
        if depth > 1 {
            let (os, ds) = (o.to_lanes(), d.to_lanes());
            lanes_of(alive, |k| {
                hits[k] = geo.closest_hit(os[k], ds[k], f32::INFINITY);
            });
        }
        rays = rays.wrapping_add(U8::splat(1).and_mask(alive));
        let h = hits8(&hits);
        if depth == 1 {
            lanes_of(alive.and_not(h.mask), |k| {
                out[k].radiance = integ.background;
                out[k].direct = integ.background;
            });
        }
        alive = alive.and(h.mask);
        if !alive.any() {
            break;
        }
        let prim = U8::splat(0).blend(h.prim, alive);
        // Every lane's `prim` is a triangle index (0 where the lane is dead, and the scene has
        // triangles).
        let ([p0, p1, p2], ng_tri, object) = gather_triangle(&geo.tris, geo.faces.len(), prim);
        let [b0, b1, b2] = h.b;
        let (q0, q1, q2) = (p0.scale(b0), p1.scale(b1), p2.scale(b2));
        let p = q0.add(q1).add(q2);
        let err = q0
            .abs()
            .add(q1.abs())
            .add(q2.abs())
            .scale(F8::splat(gamma(7)));
        let mut ng = ng_tri.blend(d.neg(), ng_tri.is_zero());
        let front = ng.dot(d).lt(zero);
        let mut ns = ng;
        if lanes.any_smooth {
            let mut smooth = 0;
            let pr = prim.to_array();
            lanes_of(alive, |k| {
                smooth |= (geo.tris[pr[k] as usize].smooth as u32) << k
            });
            let smooth = M8::from_bits(smooth);
            let at = prim.wrapping_mul(U8::splat(TRI_FLOATS));
            // SAFETY: `prim` indexes `geo.tris` in every lane, as above.
            let (n0, n1, n2) = unsafe {
                (
                    V3::gather(tris, at.wrapping_add(U8::splat(TRI_N))),
                    V3::gather(tris, at.wrapping_add(U8::splat(TRI_N + 3))),
                    V3::gather(tris, at.wrapping_add(U8::splat(TRI_N + 6))),
                )
            };
            let v = n0.scale(b0).add(n1.scale(b1)).add(n2.scale(b2));
            let rcp = one.div(v.length());
            let ok = rcp.is_finite().and(rcp.gt(zero));
            let v = v.scale(rcp).and(ok);
            let v = v.blend(ng, v.is_zero().or(M8::all().and_not(v.is_finite())));
            let v = v.blend(v.neg(), v.dot(ng).lt(zero));
            ns = ns.blend(v, smooth);
        }
        ng = ng.neg().blend(ng, front);
        ns = ns.neg().blend(ns, front);
        let face = object.wrapping_mul(U8::splat(FACE_FLOATS));
        let back = U8::splat(3).blend(U8::splat(0), front);
        // SAFETY: `object` indexes `geo.faces` (checked by `gather_triangle`), and `lanes.faces`
        // holds 12 floats per face.
        let (kd, le) = unsafe {
            (
                V3::gather(faces, face.wrapping_add(back)),
                V3::gather(faces, face.wrapping_add(back).wrapping_add(U8::splat(6))),
            )
        };
        let black = kd.is_zero();
        if depth == 1 {
            let (nsl, pl, kdl, lel) = (ns.to_lanes(), p.to_lanes(), kd.to_lanes(), le.to_lanes());
            lanes_of(alive, |k| {
                let s = &mut out[k];
                s.hit = true;
                s.normal = nsl[k];
                s.position = pl[k];
                s.depth = (pl[k] - integ.eye).length();
                s.albedo = if kdl[k] == Vec3::ZERO { lel[k] } else { kdl[k] };
            });
        }
        let emits = alive.and_not(le.is_zero());
        if emits.any() {
            let w = if depth == 1 {
                one
            } else {
                let light_pdf = if area_pdf.is_empty() {
                    zero
                } else {
                    // SAFETY: the table has one entry per triangle.
                    let per_area = unsafe { F8::gather(area_pdf.as_ptr(), prim) };
                    let cos_l = ng_tri.dot(d).abs();
                    let pdf = per_area.mul(h.t).mul(h.t).div(cos_l);
                    pdf.and(per_area.ne(zero).and(cos_l.ne(zero)))
                };
                power_heuristic8(prev_pdf, light_pdf)
            };
            let c = beta.mul(le).scale(w).and(emits);
            radiance = radiance.add(c);
            if depth <= 2 {
                direct = direct.add(c);
            }
        }
        if depth >= integ.max_depth {
            break;
        }
        alive = alive.and_not(black);
        if !alive.any() {
            break;
        }
        let u_light = if lights.has_area() {
            sampler.next_2d()
        } else {
            sampler.skip();
            [zero; 2]
        };
        // No specular lobe: the lobe choice's dimension is never drawn.
        sampler.skip();
        let u_bsdf = sampler.next_2d();
        let u_rr = if depth >= RR_DEPTH {
            sampler.next_1d()
        } else {
            sampler.skip();
            zero
        };
        let wo = d.neg();
        let n = ns;
        let outside = offset_ray_origin8(p, err, ng);
        let usable = |w: V3| w.dot(ng).gt(zero).and(w.dot(n).gt(zero));
        let sees_wo = n.dot(wo).gt(zero);
        if lights.has_area() {
            let (emissive, cdf) = lights.selection();
            let (lprim, lu) = if emissive.len() <= MAX_LANE_PICK {
                pick8(emissive, cdf, u_light[0])
            } else {
                let ux = u_light[0].to_array();
                let (mut lprim, mut lu) = ([0u32; 8], [0f32; 8]);
                lanes_of(alive, |k| (lprim[k], lu[k]) = lights.pick(ux[k]));
                (U8::from_array(lprim), F8::from_array(lu))
            };
            // `pick` returns triangle indices (0 in dead lanes).
            let ([l0, l1, l2], lng, lobj) = gather_triangle(&geo.tris, geo.faces.len(), lprim);
            let su = lu.sqrt();
            let lb0 = one.sub(su);
            let lb1 = u_light[1].mul(su);
            let lb2 = one.sub(lb0).sub(lb1).max(zero);
            let x = l0.scale(lb0).add(l1.scale(lb1)).add(l2.scale(lb2));
            let v = x.sub(p);
            let d2 = v.dot(v);
            let dist = d2.sqrt();
            let wi = v.scale(one.div(dist));
            let cos_l = lng.dot(wi.neg());
            let lface = lobj.wrapping_mul(U8::splat(FACE_FLOATS));
            let lside = U8::splat(9).blend(U8::splat(6), cos_l.gt(zero));
            // SAFETY: the light's object indexes `geo.faces` (checked by `gather_triangle`).
            let lle = unsafe { V3::gather(faces, lface.wrapping_add(lside)) };
            // SAFETY: a light triangle has an entry in the table.
            let per_area = unsafe { F8::gather(area_pdf.as_ptr(), lprim) };
            let pdf = per_area.mul(d2).div(cos_l.abs());
            let cos_i = wi.dot(n);
            let f = kd.scale(F8::splat(FRAC_1_PI));
            let ok = alive
                .and(dist.gt(zero))
                .and_not(lle.is_zero())
                .and(cos_l.ne(zero))
                .and(pdf.is_finite())
                .and(pdf.gt(zero))
                .and(usable(wi))
                .and(n.dot(wi).gt(zero))
                .and(sees_wo)
                .and_not(f.is_zero());
            if ok.any() {
                let v2 = x.sub(outside);
                let dist2 = v2.length();
                let dir = v2.scale(one.div(dist2));
                let t_max = dist2.mul(F8::splat(1.0 - SHADOW_EPSILON));
                let w = power_heuristic8(pdf, cos_i.mul(F8::splat(FRAC_1_PI)));
                let (po, dl, tl, d2l) = (
                    outside.to_lanes(),
                    dir.to_lanes(),
                    t_max.to_array(),
                    dist2.to_array(),
                );
                let mut seen = 0;
                rays = rays.wrapping_add(U8::splat(1).and_mask(ok));
                lanes_of(ok, |k| {
                    if d2l[k] > 0.0 && !geo.occluded(po[k], dl[k], tl[k]) {
                        seen |= 1 << k;
                    }
                });
                let c = f.mul(lle).scale(cos_i.mul(w).div(pdf));
                // Masked last: a dead lane's throughput may be anything, NaN included.
                let c = beta.mul(c).and(M8::from_bits(seen));
                radiance = radiance.add(c);
                if depth == 1 {
                    direct = direct.add(c);
                }
            }
        }
        let wi = cosine_hemisphere8(n, u_bsdf);
        let pdf = n.dot(wi).mul(F8::splat(FRAC_1_PI));
        alive = alive.and(sees_wo).and(pdf.gt(zero)).and(usable(wi));
        beta = beta.mul(kd);
        alive = alive.and(beta.is_finite()).and_not(beta.is_zero());
        if depth >= RR_DEPTH {
            let q = beta.x.max(beta.y).max(beta.z).min(F8::splat(0.95));
            alive = alive.and(u_rr.lt(q));
            beta = beta.div(q);
        }
        if !alive.any() {
            break;
        }
        prev_pdf = pdf;
        o = outside;
        d = wi;
        depth += 1;
    }
    let (r, dl, rays) = (radiance.to_lanes(), direct.to_lanes(), rays.to_array());
    for (k, s) in out.iter_mut().enumerate() {
        s.rays = rays[k];
        if s.hit {
            s.radiance = r[k];
            s.direct = dl[k];
        }
    }
    out
}

#[cfg(test)]
mod tests;
