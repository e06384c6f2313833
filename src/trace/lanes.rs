//! Eight camera paths of one pixel at once, one per AVX2 lane, for scenes where every surface is
//! Lambertian and every light is an emissive triangle (the Cornell box's case, and most
//! global-illumination test scenes).
//!
//! It is the scalar integrator ([`Integrator::trace_from`]) written for lanes: the same random
//! numbers ([`Sampler8`] draws exactly what the scalar sampler draws), the same operations in
//! the same order, so a lane's path is the scalar path up to the rare rounding difference that
//! flips a branch. Rays are still traced one at a time; what runs eight-wide is everything
//! around them (hit points, normals, emission and MIS weights, light samples, the BSDF sample,
//! throughput and Russian roulette), which took about two thirds of a path's time.

use std::f32::consts::{FRAC_1_PI, PI};
use std::mem::{offset_of, size_of};

use glam::Vec3;

use super::accel::Hit;
use super::geometry::{Geometry, Triangle};
use super::integrator::{Integrator, PathSample, RR_DEPTH, SHADOW_EPSILON};
use super::lights::Lights;
use super::sampler8::Sampler8;
use super::simd8::{F8, M8, U8};
use super::triangle::gamma;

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

/// Eight vectors, one per lane.
#[derive(Clone, Copy)]
struct V3 {
    x: F8,
    y: F8,
    z: F8,
}

impl V3 {
    #[inline]
    #[target_feature(enable = "avx2")]
    fn splat(v: Vec3) -> Self {
        Self {
            x: F8::splat(v.x),
            y: F8::splat(v.y),
            z: F8::splat(v.z),
        }
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    fn from_lanes(v: [Vec3; 8]) -> Self {
        Self {
            x: F8::from_array(v.map(|v| v.x)),
            y: F8::from_array(v.map(|v| v.y)),
            z: F8::from_array(v.map(|v| v.z)),
        }
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    fn to_lanes(self) -> [Vec3; 8] {
        let (x, y, z) = (self.x.to_array(), self.y.to_array(), self.z.to_array());
        std::array::from_fn(|k| Vec3::new(x[k], y[k], z[k]))
    }

    /// Three floats at `base[index + 0..3]` in every lane.
    ///
    /// # Safety
    /// `index + 2` must be in bounds of the allocation behind `base` in every lane.
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn gather(base: *const f32, index: U8) -> Self {
        // SAFETY: the caller keeps the three indices in bounds.
        unsafe {
            Self {
                x: F8::gather(base, index),
                y: F8::gather(base, index.wrapping_add(U8::splat(1))),
                z: F8::gather(base, index.wrapping_add(U8::splat(2))),
            }
        }
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    fn add(self, b: Self) -> Self {
        Self {
            x: self.x.add(b.x),
            y: self.y.add(b.y),
            z: self.z.add(b.z),
        }
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    fn sub(self, b: Self) -> Self {
        Self {
            x: self.x.sub(b.x),
            y: self.y.sub(b.y),
            z: self.z.sub(b.z),
        }
    }

    /// Component by component.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn mul(self, b: Self) -> Self {
        Self {
            x: self.x.mul(b.x),
            y: self.y.mul(b.y),
            z: self.z.mul(b.z),
        }
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    fn scale(self, s: F8) -> Self {
        Self {
            x: self.x.mul(s),
            y: self.y.mul(s),
            z: self.z.mul(s),
        }
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    fn div(self, s: F8) -> Self {
        Self {
            x: self.x.div(s),
            y: self.y.div(s),
            z: self.z.div(s),
        }
    }

    /// In glam's order: `(x·x' + y·y') + z·z'`.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn dot(self, b: Self) -> F8 {
        self.x.mul(b.x).add(self.y.mul(b.y)).add(self.z.mul(b.z))
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    fn length(self) -> F8 {
        self.dot(self).sqrt()
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    fn neg(self) -> Self {
        Self {
            x: self.x.neg(),
            y: self.y.neg(),
            z: self.z.neg(),
        }
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    fn abs(self) -> Self {
        Self {
            x: self.x.abs(),
            y: self.y.abs(),
            z: self.z.abs(),
        }
    }

    /// `a` where `m` is set, else `self`.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn blend(self, a: Self, m: M8) -> Self {
        Self {
            x: self.x.blend(a.x, m),
            y: self.y.blend(a.y, m),
            z: self.z.blend(a.z, m),
        }
    }

    /// `self` where `m` is set, else zero.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn and(self, m: M8) -> Self {
        Self {
            x: self.x.and(m),
            y: self.y.and(m),
            z: self.z.and(m),
        }
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    fn is_zero(self) -> M8 {
        let zero = F8::splat(0.0);
        self.x.eq(zero).and(self.y.eq(zero)).and(self.z.eq(zero))
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    fn is_finite(self) -> M8 {
        self.x
            .is_finite()
            .and(self.y.is_finite())
            .and(self.z.is_finite())
    }
}

/// The power heuristic of [`super::integrator`] in every lane.
#[inline]
#[target_feature(enable = "avx2")]
fn power_heuristic8(a: F8, b: F8) -> F8 {
    let (a2, b2) = (a.mul(a), b.mul(b));
    let sum = a2.add(b2);
    let w = a2.div(sum).and(sum.gt(F8::splat(0.0)));
    w.blend(F8::splat(1.0), a2.eq(F8::splat(f32::INFINITY)))
}

/// [`super::bsdf::cosine_hemisphere`] in every lane, operation for operation.
#[inline]
#[target_feature(enable = "avx2")]
fn cosine_hemisphere8(n: V3, u: [F8; 2]) -> V3 {
    let (one, two, zero) = (F8::splat(1.0), F8::splat(2.0), F8::splat(0.0));
    let a = two.mul(u[0]).sub(one);
    let b = two.mul(u[1]).sub(one);
    let a_wins = a.abs().gt(b.abs());
    let num = a.blend(b, a_wins);
    let den = b.blend(a, a_wins);
    let t = F8::splat(PI / 4.0).mul(num.div(den));
    let t2 = t.mul(t);
    let c = |v: f32| F8::splat(v);
    let s = t.mul(one.add(t2.mul(c(-1.0 / 6.0).add(
        t2.mul(c(1.0 / 120.0).add(t2.mul(c(-1.0 / 5040.0).add(t2.mul(c(1.0 / 362_880.0)))))),
    ))));
    let cs = one.add(t2.mul(c(-0.5).add(t2.mul(c(1.0 / 24.0).add(
        t2.mul(c(-1.0 / 720.0).add(t2.mul(c(1.0 / 40_320.0).sub(t2.mul(c(1.0 / 3_628_800.0)))))),
    )))));
    let centre = a.eq(zero).and(b.eq(zero));
    let x = den.mul(s).blend(den.mul(cs), a_wins).and_not(centre);
    let y = den.mul(cs).blend(den.mul(s), a_wins).and_not(centre);
    let z = one.sub(x.mul(x)).sub(y.mul(y)).max(zero).sqrt();
    // Duff et al.'s basis, as `super::bsdf::basis`.
    let sign = n.z.sign_one();
    let ia = F8::splat(-1.0).div(sign.add(n.z));
    let ib = n.x.mul(n.y).mul(ia);
    let t = V3 {
        x: one.add(sign.mul(n.x).mul(n.x).mul(ia)),
        y: sign.mul(ib),
        z: sign.neg().mul(n.x),
    };
    let bt = V3 {
        x: ib,
        y: sign.add(n.y.mul(n.y).mul(ia)),
        z: n.y.neg(),
    };
    t.scale(x).add(bt.scale(y)).add(n.scale(z))
}

impl F8 {
    /// `self` where `m` is clear, else 0.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn and_not(self, m: M8) -> Self {
        self.blend(F8::splat(0.0), m)
    }
}

/// [`super::triangle::offset_ray_origin`] towards the side of `n` itself.
#[inline]
#[target_feature(enable = "avx2")]
fn offset_ray_origin8(p: V3, err: V3, n: V3) -> V3 {
    let d = n.abs().dot(err);
    let offset = n.scale(d);
    let po = p.add(offset);
    let zero = F8::splat(0.0);
    let step = |v: F8, o: F8| {
        v.blend(v.next_up(), o.gt(zero))
            .blend(v.next_down(), o.lt(zero))
    };
    V3 {
        x: step(po.x, offset.x),
        y: step(po.y, offset.y),
        z: step(po.z, offset.z),
    }
}

/// One hit in every lane (zeros where a lane has none).
struct Hits8 {
    mask: M8,
    prim: U8,
    t: F8,
    b: [F8; 3],
}

#[inline]
#[target_feature(enable = "avx2")]
fn hits8(hits: &[Option<Hit>; 8]) -> Hits8 {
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
    Hits8 {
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

/// [`Lights::pick`] in every lane, for a few emitters: the triangle is the count of
/// cumulative weights at or below `u` (as `partition_point`), and `u` is rescaled within its
/// slice with the same operations.
#[inline]
#[target_feature(enable = "avx2")]
fn pick8(emissive: &[u32], cdf: &[f32], u: F8) -> (U8, F8) {
    let n = emissive.len();
    if n == 1 {
        return (U8::splat(emissive[0]), u);
    }
    let mut k = U8::splat(0);
    for &c in cdf {
        k = k.wrapping_add(U8::splat(1).and_mask(F8::splat(c).le(u)));
    }
    let k = k.min(U8::splat(n as u32 - 1));
    let km1 = k.max(U8::splat(1)).wrapping_add(U8::splat(u32::MAX));
    // SAFETY: `k` and `k - 1` (clamped to 0) are below `n`, the length of both tables.
    let (hi, lo, prim) = unsafe {
        (
            F8::gather(cdf.as_ptr(), k),
            F8::gather(cdf.as_ptr(), km1),
            U8::gather(emissive.as_ptr(), k),
        )
    };
    let zero = F8::splat(0.0);
    let lo = lo.and_not(k.eq(U8::splat(0)));
    let width = hi.sub(lo);
    let r = u
        .sub(lo)
        .div(width)
        .blend(F8::splat(0.5), width.gt(zero).not());
    let r = r.max(zero).min(F8::splat(1.0 - f32::EPSILON / 2.0));
    (prim, r)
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
                hits[k] = geo.accel.closest_hit(os[k], ds[k], f32::INFINITY);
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
                    if d2l[k] > 0.0 && !geo.accel.occluded(po[k], dl[k], tl[k]) {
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
mod tests {
    use super::*;
    use crate::scene::Scene;
    use crate::trace::camera::Camera;
    use crate::trace::sampler::Sampler;

    fn cbox() -> Scene {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/cbox-area.toml");
        let mut scene = crate::scene::load_scene(&path).expect("cbox-area scene");
        scene.settings.width = 24;
        scene.settings.height = 24;
        scene
    }

    /// Every pixel's first eight paths, in lanes and one by one.
    fn both_ways(scene: &Scene) -> Vec<(PathSample, PathSample)> {
        let geo = Geometry::new(scene).expect("geometry");
        let lights = Lights::new(scene, &geo);
        let integ = Integrator::new(scene, &geo, &lights, scene.settings.max_depth, false, true);
        assert!(integ.lanes.is_some(), "the Cornell box runs in lanes");
        let camera = Camera::new(scene);
        let (w, h) = (scene.settings.width, scene.settings.height);
        let mut pairs = Vec::new();
        for index in 0..w * h {
            let (x, y) = (index % w, index / w);
            for first in [0, 8, 64] {
                let mut lanes: [Sampler; 8] =
                    std::array::from_fn(|k| Sampler::new(index, first + k as u32, 1));
                let mut scalar = lanes.clone();
                let rays = std::array::from_fn(|k| camera.ray(x, y, lanes[k].next_2d()));
                scalar.iter_mut().for_each(|s| {
                    s.next_2d();
                });
                let hits = geo.accel.closest_hit8(&rays, f32::INFINITY);
                let got = integ.trace8(&rays, &hits, &mut lanes);
                for k in 0..8 {
                    let want = integ.trace_from(rays[k].0, rays[k].1, hits[k], &mut scalar[k]);
                    pairs.push((got[k], want));
                }
            }
        }
        pairs
    }

    /// The Cornell box plus a smooth diffuse sphere, a smooth emissive sphere of many
    /// triangles (more emitters than the lanes' comparison pick takes), two-sided lighting
    /// with other colours behind, and a low depth limit.
    fn variations() -> Vec<Scene> {
        use crate::scene::{FacedMaterial, Material, Object, Shading, primitives};
        use glam::Mat4;
        let plain = cbox();
        let mut extra = cbox();
        extra.light_model.two_sided = true;
        let lambert = |kd: Vec3, e: Vec3| Material {
            ambient: Vec3::ZERO,
            diffuse: kd,
            specular: Vec3::ZERO,
            emission: e,
            shininess: 0.0,
            alpha: 1.0,
        };
        for (name, centre, radius, front, back) in [
            (
                "ball",
                Vec3::new(-0.4, 0.4, 0.3),
                0.3,
                lambert(Vec3::new(0.2, 0.5, 0.8), Vec3::ZERO),
                lambert(Vec3::splat(0.3), Vec3::ZERO),
            ),
            (
                "lamp",
                Vec3::new(0.5, 1.5, -0.3),
                0.15,
                lambert(Vec3::splat(0.5), Vec3::new(2.0, 3.0, 4.0)),
                lambert(Vec3::splat(0.1), Vec3::new(1.0, 0.0, 0.0)),
            ),
        ] {
            extra.objects.push(Object {
                name: name.to_string(),
                mesh: std::sync::Arc::new(primitives::uv_sphere(6, 12, 1.0)),
                material: FacedMaterial { front, back },
                transform: Mat4::from_translation(centre) * Mat4::from_scale(Vec3::splat(radius)),
                shading: Some(Shading::Phong),
            });
        }
        let mut shallow = cbox();
        shallow.settings.max_depth = 3;
        vec![plain, extra, shallow]
    }

    #[test]
    fn lanes_trace_the_scalar_paths() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            eprintln!("no AVX2 on this CPU: paths are never traced in lanes");
            return;
        }
        for (v, scene) in variations().iter().enumerate() {
            let pairs = both_ways(scene);
            let close = |a: Vec3, b: Vec3| {
                (a - b).abs().max_element() <= 1e-5 * (1.0 + b.abs().max_element())
            };
            let mut differ = 0;
            for (got, want) in &pairs {
                assert_eq!(got.hit, want.hit);
                assert_eq!(got.albedo, want.albedo);
                assert!(
                    close(got.normal, want.normal),
                    "{} vs {}",
                    got.normal,
                    want.normal
                );
                assert!((got.depth - want.depth).abs() <= 1e-6 * want.depth);
                if !(close(got.radiance, want.radiance)
                    && close(got.direct, want.direct)
                    && got.rays == want.rays)
                {
                    differ += 1;
                }
            }
            // A rounding difference may flip one branch of a long path, rarely.
            assert!(
                differ * 1000 <= pairs.len(),
                "scene {v}: {differ} of {} paths differ",
                pairs.len()
            );
        }
    }
}
