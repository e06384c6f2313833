//! Eight camera paths at once, one per AVX2 lane, for scenes where every surface is Lambertian
//! and every light is an emissive triangle (the Cornell box's case, and most
//! global-illumination test scenes).
//!
//! It is the scalar integrator ([`super::integrator::Integrator::trace_from`]) written for lanes: the same random
//! numbers ([`Sampler8`] draws exactly what the scalar sampler draws), the same operations in
//! the same order, so a lane's path is the scalar path up to the rare rounding difference that
//! flips a branch. Rays are still traced one at a time (through [`Geometry`]'s queries, so
//! cut-outs' holes are skipped as in the scalar path); what runs eight-wide is everything
//! around them (hit points, normals, emission and MIS weights, light samples, the BSDF sample,
//! throughput and Russian roulette), which took about two thirds of a path's time. Each lane's
//! path is at its own depth ([`flight`]), and a lane whose path ended takes the next camera
//! sample at once ([`stream`]).

use std::mem::{offset_of, size_of};

use glam::Vec3;

mod flight;
mod kernels;
mod sampler8;
pub mod stream;

use flight::Flight;

use super::accel::Hit;
use super::geometry::{Geometry, Triangle};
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

#[cfg(test)]
mod tests;
