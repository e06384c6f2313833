//! The per-vertex computations of the eight-path integrator that stand on their own: MIS
//! weight, cosine sample, ray-origin offset and light choice, each the scalar code's operations
//! in the scalar code's order.

use std::f32::consts::PI;

use crate::trace::bsdf::{COS_TAYLOR, SIN_TAYLOR};
use crate::trace::simd::{F8, U8, V3};

/// The integrator's power heuristic in every lane.
#[inline]
#[target_feature(enable = "avx2")]
pub fn power_heuristic8(a: F8, b: F8) -> F8 {
    let (a2, b2) = (a.mul(a), b.mul(b));
    let sum = a2.add(b2);
    let w = a2.div(sum).and(sum.gt(F8::splat(0.0)));
    w.blend(F8::splat(1.0), a2.eq(F8::splat(f32::INFINITY)))
}

/// `bsdf::sampling::cosine_hemisphere` in every lane, operation for operation.
#[inline]
#[target_feature(enable = "avx2")]
pub fn cosine_hemisphere8(n: V3, u: [F8; 2]) -> V3 {
    let (one, two, zero) = (F8::splat(1.0), F8::splat(2.0), F8::splat(0.0));
    let a = two.mul(u[0]).sub(one);
    let b = two.mul(u[1]).sub(one);
    let a_wins = a.abs().gt(b.abs());
    let num = a.blend(b, a_wins);
    let den = b.blend(a, a_wins);
    let t = F8::splat(PI / 4.0).mul(num.div(den));
    let t2 = t.mul(t);
    let horner = |c: &[f32]| {
        let last = F8::splat(c[c.len() - 1]);
        c.iter()
            .rev()
            .skip(1)
            .fold(last, |acc, &k| F8::splat(k).add(t2.mul(acc)))
    };
    let s = t.mul(horner(&SIN_TAYLOR));
    let cs = horner(&COS_TAYLOR);
    let centre = a.eq(zero).and(b.eq(zero));
    let x = den.mul(s).blend(den.mul(cs), a_wins).and_not(centre);
    let y = den.mul(cs).blend(den.mul(s), a_wins).and_not(centre);
    let z = one.sub(x.mul(x)).sub(y.mul(y)).max(zero).sqrt();
    // Duff et al.'s basis, as `bsdf::basis`.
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

/// [`offset_ray_origin`](crate::trace::accel::triangle::offset_ray_origin) towards the side of `n`
/// itself.
#[inline]
#[target_feature(enable = "avx2")]
pub fn offset_ray_origin8(p: V3, err: V3, n: V3) -> V3 {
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

/// [`Lights::pick`](crate::trace::lights::Lights::pick) in every lane, for a few emitters: the triangle is the count of
/// cumulative weights at or below `u` (as `partition_point`), and `u` is rescaled within its
/// slice with the same operations.
#[inline]
#[target_feature(enable = "avx2")]
pub fn pick8(emissive: &[u32], cdf: &[f32], u: F8) -> (U8, F8) {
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
