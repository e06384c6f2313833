//! Low-discrepancy samples: Owen-scrambled, index-shuffled Sobol (0,2)-sequences in every pair of
//! dimensions ("padding"), after Burley, "Practical Hash-based Owen Scrambling" (JCGT 2020,
//! <https://jcgt.org/published/0009/04/01/>), the scheme behind pbrt-v4's padded Sobol sampler.
//!
//! Each draw depends only on (pixel, sample index, dimension, seed), never on thread or tile
//! order, so images are bit-identical for any thread count. Any prefix of `2^k` samples of a
//! pixel is stratified in each 2D projection, so error falls faster than `1/√spp` where the
//! integrand is smooth.

/// Sobol dimension 1, bit by bit: direction numbers `v₀ = 2³¹`, `vₖ₊₁ = vₖ ^ (vₖ >> 1)`.
const fn sobol1_slow(mut i: u32) -> u32 {
    let mut v = 1u32 << 31;
    let mut r = 0;
    while i != 0 {
        if i & 1 != 0 {
            r ^= v;
        }
        i >>= 1;
        v ^= v >> 1;
    }
    r
}

/// `SOBOL1[k][b]`: the XOR of the direction numbers selected by byte `b` at byte position `k`
/// (the generator is linear over GF(2), so a 32-bit index takes four lookups).
static SOBOL1: [[u32; 256]; 4] = {
    let mut t = [[0u32; 256]; 4];
    let mut k = 0;
    while k < 4 {
        let mut b = 0;
        while b < 256 {
            t[k][b] = sobol1_slow((b as u32) << (8 * k));
            b += 1;
        }
        k += 1;
    }
    t
};

/// `SOBOL1` with every entry bit-reversed (reversal is linear over XOR too), so that
/// `sobol1_reversed(i) == sobol1(i).reverse_bits()` costs no reversal.
pub(super) static SOBOL1_REV: [[u32; 256]; 4] = {
    let mut t = SOBOL1;
    let mut k = 0;
    while k < 4 {
        let mut b = 0;
        while b < 256 {
            t[k][b] = t[k][b].reverse_bits();
            b += 1;
        }
        k += 1;
    }
    t
};

#[inline(always)]
fn sobol1_reversed(i: u32) -> u32 {
    SOBOL1_REV[0][(i & 0xff) as usize]
        ^ SOBOL1_REV[1][((i >> 8) & 0xff) as usize]
        ^ SOBOL1_REV[2][((i >> 16) & 0xff) as usize]
        ^ SOBOL1_REV[3][(i >> 24) as usize]
}

#[cfg(test)]
fn sobol1(i: u32) -> u32 {
    SOBOL1[0][(i & 0xff) as usize]
        ^ SOBOL1[1][((i >> 8) & 0xff) as usize]
        ^ SOBOL1[2][((i >> 16) & 0xff) as usize]
        ^ SOBOL1[3][(i >> 24) as usize]
}

/// Laine–Karras style hash permutation: scrambles higher bits depending only on lower ones.
#[inline(always)]
pub(super) fn laine_karras(mut x: u32, seed: u32) -> u32 {
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x6c50_b47c);
    x ^= x.wrapping_mul(0xb82f_1e52);
    x ^= x.wrapping_mul(0xc7af_e638);
    x ^= x.wrapping_mul(0x8d22_f6e6);
    x
}

/// Owen scrambling of a 32-bit fraction (nested uniform scramble), given the fraction with its
/// bits reversed: `owen(x) = reverse(lk(reverse(x)))`. Sobol dimension 0 is the van der Corput
/// sequence `reverse_bits(i)`, so its scrambled form is `reverse(lk(i))`. Reversals cost a dozen
/// instructions each on baseline x86-64, so callers pass pre-reversed values.
#[inline(always)]
fn owen_of_reversed(x_reversed: u32, seed: u32) -> u32 {
    laine_karras(x_reversed, seed).reverse_bits()
}

/// A 32-bit integer hash (Wellons' lowbias32).
#[inline(always)]
pub const fn hash(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x21f0_aaad);
    x ^= x >> 15;
    x = x.wrapping_mul(0x735a_2d97);
    x ^= x >> 15;
    x
}

#[inline(always)]
fn hash2(a: u32, b: u32) -> u32 {
    hash(a ^ half_hash(b))
}

/// The half of [`hash2`] that depends only on its second argument.
#[inline(always)]
pub(super) const fn half_hash(b: u32) -> u32 {
    hash(b).wrapping_add(HALF_HASH_OFFSET)
}

/// What [`half_hash`] adds to the hash of its argument.
pub(super) const HALF_HASH_OFFSET: u32 = 0x9e37_79b9;

#[inline(always)]
fn to_unit(x: u32) -> f32 {
    // 24 bits so the result is strictly below 1.
    (x >> 8) as f32 * (1.0 / (1u32 << 24) as f32)
}

/// [`half_hash`] of the first dimensions: the half of [`hash2`] that does not depend on the
/// pixel (four dimensions a vertex, so 64 bounces).
pub(super) static DIMENSION_HASHES: [u32; 256] = {
    let mut t = [0u32; 256];
    let mut d = 0;
    while d < 256 {
        t[d] = half_hash(d as u32);
        d += 1;
    }
    t
};

/// `hash2(pixel_seed, dim)`, with the hash of the dimension looked up.
#[inline(always)]
pub(super) fn dimension_seed(pixel_seed: u32, dim: u32) -> u32 {
    let h = DIMENSION_HASHES
        .get(dim as usize)
        .copied()
        .unwrap_or_else(|| half_hash(dim));
    hash(pixel_seed ^ h)
}

/// Seeds of the three scrambles a draw makes after its index shuffle.
pub(super) const SEED_X: u32 = 0x5bd1_e995;
pub(super) const SEED_Y: u32 = 0x68e3_1da4;
pub(super) const SEED_1D: u32 = 0x1b87_3593;

/// The sample stream of one (pixel, sample index): each call takes the next dimension.
#[derive(Debug, Clone)]
pub struct Sampler {
    pub(super) pixel_seed: u32,
    /// The sample index with its bits reversed (what the index shuffle scrambles).
    pub(super) index_reversed: u32,
    pub(super) dim: u32,
}

impl Sampler {
    /// `pixel` is the pixel's linear index; `seed` the render's seed.
    pub fn new(pixel: u32, index: u32, seed: u64) -> Self {
        let s = hash2((seed as u32) ^ hash((seed >> 32) as u32), pixel);
        Self {
            pixel_seed: s,
            index_reversed: index.reverse_bits(),
            dim: 0,
        }
    }

    fn next_seed(&mut self) -> u32 {
        let s = dimension_seed(self.pixel_seed, self.dim);
        self.dim += 1;
        s
    }

    /// A point of a shuffled, Owen-scrambled Sobol (0,2)-sequence in `[0,1)²`.
    pub fn next_2d(&mut self) -> [f32; 2] {
        let s = self.next_seed();
        let i = owen_of_reversed(self.index_reversed, s);
        // owen(sobol0(i)) = reverse(lk(reverse(reverse(i)))) = reverse(lk(i)).
        [
            to_unit(laine_karras(i, hash(s ^ SEED_X)).reverse_bits()),
            to_unit(owen_of_reversed(sobol1_reversed(i), hash(s ^ SEED_Y))),
        ]
    }

    /// Skips one dimension (1D or 2D) without computing it; later draws are unchanged.
    pub fn skip(&mut self) {
        self.dim += 1;
    }

    /// A shuffled, Owen-scrambled van der Corput point in `[0,1)`.
    pub fn next_1d(&mut self) -> f32 {
        let s = self.next_seed();
        let i = owen_of_reversed(self.index_reversed, s);
        to_unit(laine_karras(i, hash(s ^ SEED_1D)).reverse_bits())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sobol_first_points_and_table_lookup() {
        let xs: Vec<u32> = (0..4).map(sobol1).collect();
        assert_eq!(xs, vec![0, 1 << 31, 3 << 30, 1 << 30]);
        for i in [5u32, 0xdead_beef, u32::MAX, 1 << 31, 0x0102_0304] {
            assert_eq!(sobol1(i), sobol1_slow(i));
            assert_eq!(sobol1_reversed(i), sobol1_slow(i).reverse_bits());
        }
    }

    #[test]
    fn power_of_two_prefixes_are_stratified() {
        // 16 samples of one pixel: exactly one in each 4x4 cell (a (0,2)-net stays one when
        // Owen-scrambled and its index shuffled).
        for pixel in [0, 7, 12345] {
            let mut cells = [0u32; 16];
            for i in 0..16 {
                let mut s = Sampler::new(pixel, i, 3);
                s.next_1d();
                let [x, y] = s.next_2d();
                cells[(x * 4.0) as usize * 4 + (y * 4.0) as usize] += 1;
            }
            assert!(cells.iter().all(|&c| c == 1), "{cells:?}");
        }
    }

    #[test]
    fn looked_up_dimension_hashes_are_hash2() {
        let mut s = Sampler::new(11, 3, 5);
        let pixel_seed = s.pixel_seed;
        for d in 0..300 {
            assert_eq!(s.next_seed(), hash2(pixel_seed, d), "dimension {d}");
        }
    }

    #[test]
    fn skipping_a_dimension_leaves_later_draws_unchanged() {
        let mut a = Sampler::new(3, 5, 7);
        let mut b = a.clone();
        a.next_1d();
        b.skip();
        assert_eq!(a.next_2d(), b.next_2d());
    }

    #[test]
    fn depends_only_on_pixel_index_and_seed() {
        let a = Sampler::new(5, 9, 1).next_2d();
        let b = Sampler::new(5, 9, 1).next_2d();
        let c = Sampler::new(5, 9, 2).next_2d();
        assert_eq!(a, b);
        assert_ne!(a, c);
    }
}
