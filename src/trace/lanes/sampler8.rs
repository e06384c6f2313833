//! [`Sampler`]'s streams for eight samples of one pixel at once, one per AVX2 lane, for the
//! eight-path integrator ([`super`]).
//!
//! The samples of one pixel share every per-dimension seed (they depend on the pixel and the
//! dimension only), so each draw hashes its seeds once for all eight lanes; only the index
//! shuffle, the Sobol generator and the Owen scrambles run per lane. Every lane returns
//! exactly the bits its scalar [`Sampler`] would.

use crate::trace::sampler::{SEED_1D, SEED_X, SEED_Y, SOBOL1_REV, Sampler, dimension_seed, hash};
use crate::trace::simd::{F8, U8};

/// Eight sample streams of one pixel, all at the same dimension.
pub struct Sampler8 {
    pixel_seed: u32,
    index_reversed: U8,
    dim: u32,
}

/// [`crate::trace::sampler::laine_karras`] in every lane, with one seed for all.
#[inline]
#[target_feature(enable = "avx2")]
fn laine_karras8(x: U8, seed: u32) -> U8 {
    let mut x = x.wrapping_add(U8::splat(seed));
    for k in [0x6c50_b47c, 0xb82f_1e52, 0xc7af_e638, 0x8d22_f6e6] {
        x = x.xor(x.wrapping_mul(U8::splat(k)));
    }
    x
}

#[inline]
#[target_feature(enable = "avx2")]
fn sobol1_reversed8(i: U8) -> U8 {
    U8::lookup(&SOBOL1_REV[0], i)
        .xor(U8::lookup(&SOBOL1_REV[1], i.shr::<8>()))
        .xor(U8::lookup(&SOBOL1_REV[2], i.shr::<16>()))
        .xor(U8::lookup(&SOBOL1_REV[3], i.shr::<24>()))
}

#[inline]
#[target_feature(enable = "avx2")]
fn to_unit8(x: U8) -> F8 {
    x.shr::<8>()
        .to_f32()
        .mul(F8::splat(1.0 / (1u32 << 24) as f32))
}

impl Sampler8 {
    /// The lanes continue the eight scalar streams, which must belong to one pixel and stand
    /// at one dimension; `None` otherwise.
    #[target_feature(enable = "avx2")]
    pub fn from_lanes(lanes: &[Sampler; 8]) -> Option<Self> {
        let (pixel_seed, dim) = (lanes[0].pixel_seed, lanes[0].dim);
        if lanes
            .iter()
            .any(|s| s.pixel_seed != pixel_seed || s.dim != dim)
        {
            return None;
        }
        Some(Self {
            pixel_seed,
            index_reversed: U8::from_array(std::array::from_fn(|k| lanes[k].index_reversed)),
            dim,
        })
    }

    fn next_seed(&mut self) -> u32 {
        let s = dimension_seed(self.pixel_seed, self.dim);
        self.dim += 1;
        s
    }

    /// [`Sampler::next_2d`] in every lane.
    #[target_feature(enable = "avx2")]
    pub fn next_2d(&mut self) -> [F8; 2] {
        let s = self.next_seed();
        let i = laine_karras8(self.index_reversed, s).reverse_bits();
        [
            to_unit8(laine_karras8(i, hash(s ^ SEED_X)).reverse_bits()),
            to_unit8(laine_karras8(sobol1_reversed8(i), hash(s ^ SEED_Y)).reverse_bits()),
        ]
    }

    /// [`Sampler::next_1d`] in every lane.
    #[target_feature(enable = "avx2")]
    pub fn next_1d(&mut self) -> F8 {
        let s = self.next_seed();
        let i = laine_karras8(self.index_reversed, s).reverse_bits();
        to_unit8(laine_karras8(i, hash(s ^ SEED_1D)).reverse_bits())
    }

    /// [`Sampler::skip`].
    pub fn skip(&mut self) {
        self.dim += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn avx2() -> bool {
        std::arch::is_x86_feature_detected!("avx2")
    }

    /// Compares eight lanes with eight scalar streams over 300 dimensions.
    #[target_feature(enable = "avx2")]
    fn compare(pixel: u32, first: u32, seed: u64) {
        let mut scalar: [Sampler; 8] =
            std::array::from_fn(|k| Sampler::new(pixel, first.wrapping_add(k as u32), seed));
        let mut lanes = Sampler8::from_lanes(&scalar).expect("one pixel");
        for d in 0..300 {
            if d % 3 == 0 {
                let got = lanes.next_1d().to_array();
                for (k, s) in scalar.iter_mut().enumerate() {
                    let want = s.next_1d();
                    assert_eq!(got[k].to_bits(), want.to_bits(), "1d, dim {d}, lane {k}");
                }
            } else if d % 7 == 0 {
                lanes.skip();
                scalar.iter_mut().for_each(Sampler::skip);
            } else {
                let [x, y] = lanes.next_2d().map(|v| v.to_array());
                for (k, s) in scalar.iter_mut().enumerate() {
                    let [sx, sy] = s.next_2d();
                    assert_eq!(x[k].to_bits(), sx.to_bits(), "2d x, dim {d}, lane {k}");
                    assert_eq!(y[k].to_bits(), sy.to_bits(), "2d y, dim {d}, lane {k}");
                }
            }
        }
    }

    #[test]
    fn lanes_draw_what_scalar_samplers_draw() {
        if !avx2() {
            eprintln!("no AVX2 on this CPU: the eight-lane sampler is never used");
            return;
        }
        // Indices across every byte of the Sobol tables, dimensions past the looked-up hashes.
        for (pixel, first, seed) in [
            (0, 0, 0),
            (77, 8, 3),
            (65535, 0x00ff_fff8, 9),
            (5, u32::MAX - 7, 1 << 40),
        ] {
            // SAFETY: AVX2 was detected above.
            unsafe { compare(pixel, first, seed) };
        }
    }

    #[test]
    fn lanes_must_share_a_pixel_and_a_dimension() {
        if !avx2() {
            return;
        }
        let mut scalar: [Sampler; 8] = std::array::from_fn(|k| Sampler::new(1, k as u32, 0));
        scalar[3] = Sampler::new(2, 3, 0);
        // SAFETY: AVX2 was detected above.
        assert!(unsafe { Sampler8::from_lanes(&scalar) }.is_none());
        let mut scalar: [Sampler; 8] = std::array::from_fn(|k| Sampler::new(1, k as u32, 0));
        scalar[5].skip();
        // SAFETY: AVX2 was detected above.
        assert!(unsafe { Sampler8::from_lanes(&scalar) }.is_none());
    }
}
