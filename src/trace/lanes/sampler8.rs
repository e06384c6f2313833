//! [`Sampler`]'s streams for eight samples at once, one per AVX2 lane, for the eight-path
//! integrator ([`super`]).
//!
//! Each lane has its own pixel, sample index and dimension: a lane whose path ended takes the
//! next sample (of its pixel or the next one) while the others go on, so the lanes stand at
//! different dimensions. The per-dimension seeds are hashed in every lane. Every lane returns
//! exactly the bits its scalar [`Sampler`] would.

use crate::trace::sampler::{HALF_HASH_OFFSET, SEED_1D, SEED_X, SEED_Y, SOBOL1_REV, Sampler};
use crate::trace::simd::{F8, M8, U8};

/// Eight sample streams, each at its own pixel, sample index and dimension.
pub struct Sampler8 {
    pixel_seed: U8,
    index_reversed: U8,
    dim: U8,
}

/// [`crate::trace::sampler::hash`] in every lane.
#[inline]
#[target_feature(enable = "avx2")]
fn hash8(x: U8) -> U8 {
    let x = x.xor(x.shr::<16>()).wrapping_mul(U8::splat(0x21f0_aaad));
    let x = x.xor(x.shr::<15>()).wrapping_mul(U8::splat(0x735a_2d97));
    x.xor(x.shr::<15>())
}

/// [`crate::trace::sampler::laine_karras`] in every lane, each with its own seed.
#[inline]
#[target_feature(enable = "avx2")]
fn laine_karras8(x: U8, seed: U8) -> U8 {
    let mut x = x.wrapping_add(seed);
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
    /// The lanes continue the eight scalar streams.
    #[target_feature(enable = "avx2")]
    pub fn from_lanes(lanes: &[Sampler; 8]) -> Self {
        Self {
            pixel_seed: U8::from_array(std::array::from_fn(|k| lanes[k].pixel_seed)),
            index_reversed: U8::from_array(std::array::from_fn(|k| lanes[k].index_reversed)),
            dim: U8::from_array(std::array::from_fn(|k| lanes[k].dim)),
        }
    }

    /// The lanes of `m` continue their `streams` from now on; the other lanes (and the
    /// other streams) are left as they are.
    #[target_feature(enable = "avx2")]
    pub fn set_lanes(&mut self, m: M8, streams: &[Sampler; 8]) {
        let new = Self::from_lanes(streams);
        self.pixel_seed = self.pixel_seed.blend(new.pixel_seed, m);
        self.index_reversed = self.index_reversed.blend(new.index_reversed, m);
        self.dim = self.dim.blend(new.dim, m);
    }

    /// The seed of every lane's pixel and dimension (the scalar `dimension_seed`); each lane
    /// moves on to its next dimension.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn next_seed(&mut self) -> U8 {
        let half = hash8(self.dim).wrapping_add(U8::splat(HALF_HASH_OFFSET));
        self.dim = self.dim.wrapping_add(U8::splat(1));
        hash8(self.pixel_seed.xor(half))
    }

    /// [`Sampler::next_2d`] in every lane.
    #[target_feature(enable = "avx2")]
    pub fn next_2d(&mut self) -> [F8; 2] {
        let s = self.next_seed();
        let i = laine_karras8(self.index_reversed, s).reverse_bits();
        [
            to_unit8(laine_karras8(i, hash8(s.xor(U8::splat(SEED_X)))).reverse_bits()),
            to_unit8(
                laine_karras8(sobol1_reversed8(i), hash8(s.xor(U8::splat(SEED_Y)))).reverse_bits(),
            ),
        ]
    }

    /// [`Sampler::next_1d`] in every lane.
    #[target_feature(enable = "avx2")]
    pub fn next_1d(&mut self) -> F8 {
        let s = self.next_seed();
        let i = laine_karras8(self.index_reversed, s).reverse_bits();
        to_unit8(laine_karras8(i, hash8(s.xor(U8::splat(SEED_1D)))).reverse_bits())
    }

    /// [`Sampler::skip`] in every lane.
    #[target_feature(enable = "avx2")]
    pub fn skip(&mut self) {
        self.dim = self.dim.wrapping_add(U8::splat(1));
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
        let mut lanes = Sampler8::from_lanes(&scalar);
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

    /// Lanes of different pixels, sample indices and dimensions (as after a refill) draw
    /// what their own scalar streams draw.
    #[test]
    fn lanes_of_different_pixels_and_dimensions_draw_their_own_streams() {
        if !avx2() {
            return;
        }
        let mut scalar: [Sampler; 8] =
            std::array::from_fn(|k| Sampler::new(k as u32 * 977, k as u32 * 13 + 1, 5));
        for (k, s) in scalar.iter_mut().enumerate() {
            // Lanes 250 dimensions apart and more: past the scalar sampler's table.
            (0..k * 50).for_each(|_| s.skip());
        }
        // SAFETY: AVX2 was detected above.
        unsafe {
            let mut lanes = Sampler8::from_lanes(&scalar);
            let fresh: [Sampler; 8] = std::array::from_fn(|k| Sampler::new(4, k as u32, 5));
            lanes.set_lanes(M8::from_bits(0b1000_1000), &fresh);
            scalar[3] = fresh[3].clone();
            scalar[7] = fresh[7].clone();
            for d in 0..40 {
                let [x, y] = lanes.next_2d().map(|v| v.to_array());
                let one = lanes.next_1d().to_array();
                for (k, s) in scalar.iter_mut().enumerate() {
                    let [sx, sy] = s.next_2d();
                    assert_eq!([x[k], y[k]].map(f32::to_bits), [sx, sy].map(f32::to_bits));
                    assert_eq!(one[k].to_bits(), s.next_1d().to_bits(), "dim {d} lane {k}");
                }
            }
        }
    }
}
