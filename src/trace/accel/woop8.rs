//! The watertight ray/triangle test of [`super::triangle`] (its `intersect_k`) on the eight
//! lanes of AVX registers, in the same order of operations, so that every lane's answer is the
//! scalar test's bit for bit. The lanes may be eight rays against one triangle (ray packets,
//! [`super::packet`]) or one ray against eight triangles (small scenes, [`super::flat`]): the
//! caller splats whichever side is shared.

use crate::trace::simd::{F8, M8};

/// The lanes that hit within `(0, t_max)`, with their distances, edge functions and `1/det`.
pub struct Hits8 {
    pub mask: M8,
    pub t: F8,
    pub e: [F8; 3],
    pub inv_det: F8,
}

/// `woop8!(vertex, o, s, t_max)` is an `Option<Hits8>`: `vertex(i, a)` gives coordinate `a`
/// (0, 1, 2 for the ray frame's `kx`, `ky`, `kz`) of vertex `i`, `o` the origin in the same
/// order, `s` the shear `sx, sy, sz`, all as [`F8`]. It must be expanded inside a function
/// compiled for AVX. A macro, not a function, so that it always inlines into its caller's
/// loop (a function returning `Hits8` would go through memory). The test stops as soon as no
/// lane is left: after the edge signs, then after the distance range.
macro_rules! woop8 {
    ($vertex:expr, $o:expr, $s:expr, $t_max:expr) => {{
        use $crate::trace::simd::F8;
        use $crate::trace::accel::triangle::gamma;
        let vertex = $vertex;
        let (o, s, tmax): ([F8; 3], [F8; 3], F8) = ($o, $s, $t_max);
        let zero = F8::splat(0.0);
        let mut x = [zero; 3];
        let mut y = [zero; 3];
        let mut z = [zero; 3];
        for i in 0..3 {
            let zi = vertex(i, 2).sub(o[2]);
            x[i] = vertex(i, 0).sub(o[0]).add(s[0].mul(zi));
            y[i] = vertex(i, 1).sub(o[1]).add(s[1].mul(zi));
            z[i] = zi;
        }
        let edge = |a: usize, b: usize| x[a].mul(y[b]).sub(y[a].mul(x[b]));
        let mut e = [edge(1, 2), edge(2, 0), edge(0, 1)];
        let zeros = e[0].eq(zero).or(e[1].eq(zero)).or(e[2].eq(zero)).bits();
        if zeros != 0 {
            // An edge function of exactly zero may be a rounding artefact: decide it in f64, as
            // the scalar test does, so that a ray through a shared edge hits exactly one side.
            let (xa, ya) = (x.map(|v| v.to_array()), y.map(|v| v.to_array()));
            let mut ea = e.map(|v| v.to_array());
            for l in (0..8).filter(|&l| zeros & (1 << l) != 0) {
                let p = |i: usize| (xa[i][l] as f64, ya[i][l] as f64);
                let ((x0, y0), (x1, y1), (x2, y2)) = (p(0), p(1), p(2));
                ea[0][l] = (x1 * y2 - y1 * x2) as f32;
                ea[1][l] = (x2 * y0 - y2 * x0) as f32;
                ea[2][l] = (x0 * y1 - y0 * x1) as f32;
            }
            e = ea.map(|v| F8::from_array(v));
        }
        let neg = e[0].lt(zero).or(e[1].lt(zero)).or(e[2].lt(zero));
        let pos = e[0].gt(zero).or(e[1].gt(zero)).or(e[2].gt(zero));
        let det = e[0].add(e[1]).add(e[2]);
        let inside = det.ne(zero).and_not(neg.and(pos));
        if inside.bits() == 0 {
            None
        } else {
            let zs = z.map(|zi| zi.mul(s[2]));
            let t_scaled = e[0].mul(zs[0]).add(e[1].mul(zs[1])).add(e[2].mul(zs[2]));
            let bound = tmax.mul(det);
            let behind_neg = det.lt(zero).and(t_scaled.ge(zero).or(t_scaled.lt(bound)));
            let behind_pos = det.gt(zero).and(t_scaled.le(zero).or(t_scaled.gt(bound)));
            let in_range = inside.and_not(behind_neg.or(behind_pos));
            if in_range.bits() == 0 {
                None
            } else {
                let inv_det = F8::splat(1.0).div(det);
                let t = t_scaled.mul(inv_det);
                // Conservatively reject hits whose t is not provably positive (pbrt-v4 §6.8.4).
                let max3 = |a: [F8; 3]| a[0].abs().max(a[1].abs()).max(a[2].abs());
                let (max_zt, max_xt, max_yt) = (max3(zs), max3(x), max3(y));
                let delta_z = F8::splat(gamma(3)).mul(max_zt);
                let delta_x = F8::splat(gamma(5)).mul(max_xt.add(max_zt));
                let delta_y = F8::splat(gamma(5)).mul(max_yt.add(max_zt));
                let delta_e = F8::splat(2.0).mul(
                    F8::splat(gamma(2))
                        .mul(max_xt)
                        .mul(max_yt)
                        .add(delta_y.mul(max_xt))
                        .add(delta_x.mul(max_yt)),
                );
                let max_e = max3(e);
                let delta_t = F8::splat(3.0)
                    .mul(
                        F8::splat(gamma(3))
                            .mul(max_e)
                            .mul(max_zt)
                            .add(delta_e.mul(max_zt))
                            .add(delta_z.mul(max_e)),
                    )
                    .mul(inv_det.abs());
                // `t < t_max` and `t > delta_t` are false for NaN, so NaN lanes drop out here.
                let mask = in_range.and(t.lt(tmax)).and(t.gt(delta_t));
                (mask.bits() != 0).then_some($crate::trace::accel::woop8::Hits8 {
                    mask,
                    t,
                    e,
                    inv_det,
                })
            }
        }
    }};
}

pub(super) use woop8;
