//! Eight camera paths in flight, one per AVX2 lane, each at its own depth: the scalar
//! integrator's vertex ([`Integrator::trace_from`]) written for lanes, one vertex of every live
//! path a step, so that a lane whose path ended can take a new one while the others go on.

use std::f32::consts::FRAC_1_PI;

use glam::Vec3;

use super::kernels::{cosine_hemisphere8, offset_ray_origin8, pick8, power_heuristic8};
use super::{
    FACE_FLOATS, LaneScene, MAX_LANE_PICK, Sampler8, TRI_FLOATS, TRI_N, gather_triangle, hits8,
    lanes_of,
};
use crate::trace::accel::Hit;
use crate::trace::accel::triangle::gamma;
use crate::trace::integrator::{Integrator, PathSample, RR_DEPTH, SHADOW_EPSILON};
use crate::trace::sampler::Sampler;
use crate::trace::simd::{F8, M8, U8, V3};

/// Eight paths in flight, one a lane, each at its own depth: a lane whose path ended can take
/// a new camera path ([`Flight::start`]) while the others go on.
pub struct Flight {
    /// Each lane's ray origin and direction for its next vertex.
    o: [Vec3; 8],
    d: [Vec3; 8],
    /// The camera ray's hit, for lanes at depth 1.
    hits: [Option<Hit>; 8],
    /// Lanes holding a path that goes on.
    alive: M8,
    /// Lanes given a new path since the last step (bits), and their sample streams: set up in
    /// the vectors at the next step, all at once.
    fresh: u32,
    fresh_streams: [Sampler; 8],
    beta: V3,
    prev_pdf: F8,
    radiance: V3,
    direct: V3,
    rays: U8,
    /// The vertex each lane's path is at (1 = the camera ray's hit).
    depth: U8,
    sampler: Sampler8,
    out: [PathSample; 8],
}

impl Flight {
    /// No path in any lane yet.
    #[target_feature(enable = "avx2")]
    pub fn new() -> Self {
        let idle: [Sampler; 8] = std::array::from_fn(|_| Sampler::new(0, 0, 0));
        Self {
            o: [Vec3::ZERO; 8],
            d: [Vec3::ZERO; 8],
            hits: [None; 8],
            alive: M8::none(),
            fresh: 0,
            sampler: Sampler8::from_lanes(&idle),
            fresh_streams: idle,
            beta: V3::splat(Vec3::ONE),
            prev_pdf: F8::splat(0.0),
            radiance: V3::splat(Vec3::ZERO),
            direct: V3::splat(Vec3::ZERO),
            rays: U8::splat(0),
            depth: U8::splat(1),
            out: [PathSample::default(); 8],
        }
    }

    /// The lanes holding a path (bits).
    #[target_feature(enable = "avx2")]
    pub fn busy(&self) -> u32 {
        self.alive.bits() | self.fresh
    }

    /// Lane `k`, which holds no path, starts the camera path of `ray`, whose hit is `hit`;
    /// `stream` is its sample stream after the pixel position was drawn.
    pub fn start(&mut self, k: usize, ray: (Vec3, Vec3), hit: Option<Hit>, stream: &Sampler) {
        self.o[k] = ray.0;
        self.d[k] = ray.1;
        self.hits[k] = hit;
        self.fresh_streams[k] = stream.clone();
        self.out[k] = PathSample::default();
        self.fresh |= 1 << k;
    }

    /// Sets up the fresh lanes' vectors.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn take_fresh(&mut self) {
        if self.fresh == 0 {
            return;
        }
        let lanes = M8::from_bits(self.fresh);
        self.fresh = 0;
        self.alive = self.alive.or(lanes);
        self.beta = self.beta.blend(V3::splat(Vec3::ONE), lanes);
        self.prev_pdf = self.prev_pdf.and_not(lanes);
        self.radiance = self.radiance.and(lanes.not());
        self.direct = self.direct.and(lanes.not());
        self.rays = self.rays.blend(U8::splat(0), lanes);
        self.depth = self.depth.blend(U8::splat(1), lanes);
        self.sampler.set_lanes(lanes, &self.fresh_streams);
    }

    /// The samples of the lanes `ended`, whose paths have ended, lane by lane.
    #[target_feature(enable = "avx2")]
    pub fn finish(&self, ended: M8, mut f: impl FnMut(usize, PathSample)) {
        if !ended.any() {
            return;
        }
        let (r, dl, rays) = (
            self.radiance.to_lanes(),
            self.direct.to_lanes(),
            self.rays.to_array(),
        );
        lanes_of(ended, |k| {
            let mut s = self.out[k];
            s.rays = rays[k];
            if s.hit {
                s.radiance = r[k];
                s.direct = dl[k];
            }
            f(k, s);
        });
    }

    /// One vertex of every live lane's path; returns the lanes whose path ended.
    #[target_feature(enable = "avx2")]
    pub fn step(&mut self, integ: &Integrator, lanes: &LaneScene) -> M8 {
        self.take_fresh();
        let (geo, lights) = (integ.geo, integ.lights);
        let tris = geo.tris.as_ptr().cast::<f32>();
        let faces = lanes.faces.as_ptr();
        let area_pdf = lights.area_pdf_table();
        let (zero, one) = (F8::splat(0.0), F8::splat(1.0));
        let active = self.alive;
        let depth = self.depth;
        let first_vertex = depth.eq(U8::splat(1));
        // Lanes at depth 1 have their camera ray's hit (traced in a packet).
        lanes_of(active.and_not(first_vertex), |k| {
            self.hits[k] = geo.closest_hit(self.o[k], self.d[k], f32::INFINITY);
        });
        self.rays = self.rays.wrapping_add(U8::splat(1).and_mask(active));
        let h = hits8(&self.hits);
        lanes_of(active.and(first_vertex).and_not(h.mask), |k| {
            self.out[k].radiance = integ.background;
            self.out[k].direct = integ.background;
        });
        let mut alive = active.and(h.mask);
        self.alive = alive;
        if !alive.any() {
            return active;
        }
        let d = V3::from_lanes(self.d);
        let beta = self.beta;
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
        let seen_first = alive.and(first_vertex);
        if seen_first.any() {
            let (nsl, pl, kdl, lel) = (ns.to_lanes(), p.to_lanes(), kd.to_lanes(), le.to_lanes());
            lanes_of(seen_first, |k| {
                let s = &mut self.out[k];
                s.hit = true;
                s.normal = nsl[k];
                s.position = pl[k];
                s.depth = (pl[k] - integ.eye).length();
                s.albedo = if kdl[k] == Vec3::ZERO { lel[k] } else { kdl[k] };
            });
        }
        let emits = alive.and_not(le.is_zero());
        if emits.any() {
            // Emission seen from the camera counts whole; later, weighed against the light
            // sample that could have found it.
            let w = if emits.and_not(first_vertex).any() {
                let light_pdf = if area_pdf.is_empty() {
                    zero
                } else {
                    // SAFETY: the table has one entry per triangle.
                    let per_area = unsafe { F8::gather(area_pdf.as_ptr(), prim) };
                    let cos_l = ng_tri.dot(d).abs();
                    let pdf = per_area.mul(h.t).mul(h.t).div(cos_l);
                    pdf.and(per_area.ne(zero).and(cos_l.ne(zero)))
                };
                power_heuristic8(self.prev_pdf, light_pdf).blend(one, first_vertex)
            } else {
                one
            };
            let c = beta.mul(le).scale(w).and(emits);
            self.radiance = self.radiance.add(c);
            // Direct light: emission seen at depth 1 or 2.
            let direct = depth.min(U8::splat(2)).eq(depth);
            self.direct = self.direct.add(c.and(direct));
        }
        alive = alive.and_not(depth.max(U8::splat(integ.max_depth)).eq(depth));
        alive = alive.and_not(black);
        if !alive.any() {
            self.alive = alive;
            return active.and_not(alive);
        }
        let sampler = &mut self.sampler;
        let u_light = if lights.has_area() {
            sampler.next_2d()
        } else {
            sampler.skip();
            [zero; 2]
        };
        // No specular lobe: the lobe choice's dimension is never drawn.
        sampler.skip();
        let u_bsdf = sampler.next_2d();
        let roulette = depth.max(U8::splat(RR_DEPTH)).eq(depth);
        let u_rr = if alive.and(roulette).any() {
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
                self.rays = self.rays.wrapping_add(U8::splat(1).and_mask(ok));
                lanes_of(ok, |k| {
                    if d2l[k] > 0.0 && !geo.occluded(po[k], dl[k], tl[k]) {
                        seen |= 1 << k;
                    }
                });
                let c = f.mul(lle).scale(cos_i.mul(w).div(pdf));
                // Masked last: a dead lane's throughput may be anything, NaN included.
                let c = beta.mul(c).and(M8::from_bits(seen));
                self.radiance = self.radiance.add(c);
                self.direct = self.direct.add(c.and(first_vertex));
            }
        }
        let wi = cosine_hemisphere8(n, u_bsdf);
        let pdf = n.dot(wi).mul(F8::splat(FRAC_1_PI));
        alive = alive.and(sees_wo).and(pdf.gt(zero)).and(usable(wi));
        let mut beta = beta.mul(kd);
        alive = alive.and(beta.is_finite()).and_not(beta.is_zero());
        let roulette = alive.and(roulette);
        if roulette.any() {
            let q = beta.x.max(beta.y).max(beta.z).min(F8::splat(0.95));
            alive = alive.and_not(roulette.and_not(u_rr.lt(q)));
            beta = beta.blend(beta.div(q), roulette);
        }
        self.beta = beta;
        self.prev_pdf = pdf;
        self.o = outside.to_lanes();
        self.d = wi.to_lanes();
        self.depth = depth.wrapping_add(U8::splat(1));
        self.alive = alive;
        active.and_not(alive)
    }
}
