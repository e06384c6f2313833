//! Eight lanes in one AVX register: `f32` lanes for the ray-packet traversal
//! ([`crate::trace::accel`]) and the eight-path integrator ([`crate::trace::lanes`]), `u32` lanes (AVX2) for
//! its sampler. Every method carries its `#[target_feature]`, so the types can only be used from
//! functions compiled for it, where each method inlines to one or two instructions.

use std::arch::x86_64::*;

/// Eight floats.
#[derive(Clone, Copy)]
pub struct F8(__m256);

/// Eight lane masks (all bits set or clear), as produced by comparisons.
#[derive(Clone, Copy)]
pub struct M8(__m256);

impl F8 {
    #[inline]
    #[target_feature(enable = "avx")]
    pub fn splat(v: f32) -> Self {
        Self(_mm256_set1_ps(v))
    }

    #[inline]
    #[target_feature(enable = "avx")]
    pub fn from_array(a: [f32; 8]) -> Self {
        // SAFETY: `a` holds 8 floats; the load is unaligned.
        Self(unsafe { _mm256_loadu_ps(a.as_ptr()) })
    }

    #[inline]
    #[target_feature(enable = "avx")]
    pub fn to_array(self) -> [f32; 8] {
        let mut a = [0.0; 8];
        // SAFETY: `a` has room for 8 floats; the store is unaligned.
        unsafe { _mm256_storeu_ps(a.as_mut_ptr(), self.0) };
        a
    }

    #[inline]
    #[target_feature(enable = "avx")]
    pub fn add(self, b: Self) -> Self {
        Self(_mm256_add_ps(self.0, b.0))
    }

    #[inline]
    #[target_feature(enable = "avx")]
    pub fn sub(self, b: Self) -> Self {
        Self(_mm256_sub_ps(self.0, b.0))
    }

    #[inline]
    #[target_feature(enable = "avx")]
    pub fn mul(self, b: Self) -> Self {
        Self(_mm256_mul_ps(self.0, b.0))
    }

    #[inline]
    #[target_feature(enable = "avx")]
    pub fn div(self, b: Self) -> Self {
        Self(_mm256_div_ps(self.0, b.0))
    }

    /// `min` and `max` as SSE's: the second operand where either is NaN (as glam's `Vec4`).
    #[inline]
    #[target_feature(enable = "avx")]
    pub fn min(self, b: Self) -> Self {
        Self(_mm256_min_ps(self.0, b.0))
    }

    #[inline]
    #[target_feature(enable = "avx")]
    pub fn max(self, b: Self) -> Self {
        Self(_mm256_max_ps(self.0, b.0))
    }

    #[inline]
    #[target_feature(enable = "avx")]
    pub fn abs(self) -> Self {
        Self(_mm256_andnot_ps(_mm256_set1_ps(-0.0), self.0))
    }

    #[inline]
    #[target_feature(enable = "avx")]
    pub fn lt(self, b: Self) -> M8 {
        M8(_mm256_cmp_ps::<_CMP_LT_OQ>(self.0, b.0))
    }

    #[inline]
    #[target_feature(enable = "avx")]
    pub fn le(self, b: Self) -> M8 {
        M8(_mm256_cmp_ps::<_CMP_LE_OQ>(self.0, b.0))
    }

    #[inline]
    #[target_feature(enable = "avx")]
    pub fn gt(self, b: Self) -> M8 {
        M8(_mm256_cmp_ps::<_CMP_GT_OQ>(self.0, b.0))
    }

    #[inline]
    #[target_feature(enable = "avx")]
    pub fn ge(self, b: Self) -> M8 {
        M8(_mm256_cmp_ps::<_CMP_GE_OQ>(self.0, b.0))
    }

    #[inline]
    #[target_feature(enable = "avx")]
    pub fn eq(self, b: Self) -> M8 {
        M8(_mm256_cmp_ps::<_CMP_EQ_OQ>(self.0, b.0))
    }

    /// Not equal, ordered (false where either is NaN), as glam's `cmpne`.
    #[inline]
    #[target_feature(enable = "avx")]
    pub fn ne(self, b: Self) -> M8 {
        M8(_mm256_cmp_ps::<_CMP_NEQ_OQ>(self.0, b.0))
    }

    /// The smallest lane.
    #[inline]
    #[target_feature(enable = "avx")]
    pub fn min_lane(self) -> f32 {
        let m = _mm_min_ps(
            _mm256_castps256_ps128(self.0),
            _mm256_extractf128_ps::<1>(self.0),
        );
        let m = _mm_min_ps(m, _mm_movehl_ps(m, m));
        _mm_cvtss_f32(_mm_min_ss(m, _mm_shuffle_ps::<1>(m, m)))
    }

    /// The largest lane.
    #[inline]
    #[target_feature(enable = "avx")]
    pub fn max_lane(self) -> f32 {
        let m = _mm_max_ps(
            _mm256_castps256_ps128(self.0),
            _mm256_extractf128_ps::<1>(self.0),
        );
        let m = _mm_max_ps(m, _mm_movehl_ps(m, m));
        _mm_cvtss_f32(_mm_max_ss(m, _mm_shuffle_ps::<1>(m, m)))
    }

    /// `a` where `m` is set, else `self`.
    #[inline]
    #[target_feature(enable = "avx")]
    pub fn blend(self, a: Self, m: M8) -> Self {
        Self(_mm256_blendv_ps(self.0, a.0, m.0))
    }

    /// `self·a + b`, rounded once.
    #[inline]
    #[target_feature(enable = "avx,fma")]
    pub fn mul_add(self, a: Self, b: Self) -> Self {
        Self(_mm256_fmadd_ps(self.0, a.0, b.0))
    }

    #[inline]
    #[target_feature(enable = "avx")]
    pub fn sqrt(self) -> Self {
        Self(_mm256_sqrt_ps(self.0))
    }

    #[inline]
    #[target_feature(enable = "avx")]
    pub fn neg(self) -> Self {
        Self(_mm256_xor_ps(self.0, _mm256_set1_ps(-0.0)))
    }

    /// `self` where `m` is set, else 0.
    #[inline]
    #[target_feature(enable = "avx")]
    pub fn and(self, m: M8) -> Self {
        Self(_mm256_and_ps(self.0, m.0))
    }

    /// `self` where `m` is clear, else 0.
    #[inline]
    #[target_feature(enable = "avx")]
    pub fn and_not(self, m: M8) -> Self {
        Self(_mm256_andnot_ps(m.0, self.0))
    }

    /// One with the sign of `self` (as `1.0f32.copysign(x)`).
    #[inline]
    #[target_feature(enable = "avx")]
    pub fn sign_one(self) -> Self {
        let sign = _mm256_and_ps(self.0, _mm256_set1_ps(-0.0));
        Self(_mm256_or_ps(sign, _mm256_set1_ps(1.0)))
    }

    /// Not NaN and not infinite.
    #[inline]
    #[target_feature(enable = "avx")]
    pub fn is_finite(self) -> M8 {
        self.abs().lt(Self::splat(f32::INFINITY))
    }

    /// `f32::next_up` in every lane (infinities and NaN kept).
    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn next_up(self) -> Self {
        // -0 + 0 = +0, whose successor is the smallest subnormal like every other step.
        let x = self.add(Self::splat(0.0));
        let bits = _mm256_castps_si256(x.0);
        let step = _mm256_or_si256(_mm256_srai_epi32::<31>(bits), _mm256_set1_epi32(1));
        let up = Self(_mm256_castsi256_ps(_mm256_add_epi32(bits, step)));
        self.blend(up, self.is_finite())
    }

    /// `f32::next_down` in every lane.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn next_down(self) -> Self {
        self.neg().next_up().neg()
    }

    /// Lanes `base[index]`.
    ///
    /// # Safety
    /// Every lane of `index` must be in bounds of the allocation behind `base`.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub unsafe fn gather(base: *const f32, index: U8) -> Self {
        // SAFETY: the caller keeps every index in bounds.
        Self(unsafe { _mm256_i32gather_ps::<4>(base, index.0) })
    }
}

impl M8 {
    #[inline]
    #[target_feature(enable = "avx")]
    pub fn and(self, b: Self) -> Self {
        Self(_mm256_and_ps(self.0, b.0))
    }

    #[inline]
    #[target_feature(enable = "avx")]
    pub fn or(self, b: Self) -> Self {
        Self(_mm256_or_ps(self.0, b.0))
    }

    /// `self & !b`.
    #[inline]
    #[target_feature(enable = "avx")]
    pub fn and_not(self, b: Self) -> Self {
        Self(_mm256_andnot_ps(b.0, self.0))
    }

    /// Bit `i` set where lane `i` is.
    #[inline]
    #[target_feature(enable = "avx")]
    pub fn bits(self) -> u32 {
        _mm256_movemask_ps(self.0) as u32
    }

    #[inline]
    #[target_feature(enable = "avx")]
    pub fn all() -> Self {
        Self(_mm256_castsi256_ps(_mm256_set1_epi32(-1)))
    }

    #[inline]
    #[target_feature(enable = "avx")]
    pub fn none() -> Self {
        Self(_mm256_setzero_ps())
    }

    /// The mask of the lanes set in `bits`' low eight bits.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn from_bits(bits: u32) -> Self {
        let lane = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
        let set = _mm256_and_si256(_mm256_set1_epi32(bits as i32), lane);
        Self(_mm256_castsi256_ps(_mm256_cmpeq_epi32(set, lane)))
    }

    #[inline]
    #[target_feature(enable = "avx")]
    pub fn not(self) -> Self {
        Self(_mm256_xor_ps(
            self.0,
            _mm256_castsi256_ps(_mm256_set1_epi32(-1)),
        ))
    }

    #[inline]
    #[target_feature(enable = "avx")]
    pub fn any(self) -> bool {
        self.bits() != 0
    }
}

/// Eight `u32`s (AVX2).
#[derive(Clone, Copy)]
pub struct U8(__m256i);

impl U8 {
    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn splat(v: u32) -> Self {
        Self(_mm256_set1_epi32(v as i32))
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn from_array(a: [u32; 8]) -> Self {
        // SAFETY: `a` holds 8 integers; the load is unaligned.
        Self(unsafe { _mm256_loadu_si256(a.as_ptr().cast()) })
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn to_array(self) -> [u32; 8] {
        let mut a = [0u32; 8];
        // SAFETY: `a` has room for 8 integers; the store is unaligned.
        unsafe { _mm256_storeu_si256(a.as_mut_ptr().cast(), self.0) };
        a
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn wrapping_add(self, b: Self) -> Self {
        Self(_mm256_add_epi32(self.0, b.0))
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn wrapping_mul(self, b: Self) -> Self {
        Self(_mm256_mullo_epi32(self.0, b.0))
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn xor(self, b: Self) -> Self {
        Self(_mm256_xor_si256(self.0, b.0))
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn shr<const N: i32>(self) -> Self {
        Self(_mm256_srli_epi32::<N>(self.0))
    }

    /// `u32::reverse_bits` in every lane: each nibble reversed by table, then the nibbles and
    /// bytes put in reverse order.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn reverse_bits(self) -> Self {
        let rev4 = _mm256_setr_epi8(
            0x0, 0x8, 0x4, 0xc, 0x2, 0xa, 0x6, 0xe, 0x1, 0x9, 0x5, 0xd, 0x3, 0xb, 0x7, 0xf, 0x0,
            0x8, 0x4, 0xc, 0x2, 0xa, 0x6, 0xe, 0x1, 0x9, 0x5, 0xd, 0x3, 0xb, 0x7, 0xf,
        );
        let nibble = _mm256_set1_epi8(0x0f);
        let lo = _mm256_and_si256(self.0, nibble);
        let hi = _mm256_and_si256(_mm256_srli_epi32::<4>(self.0), nibble);
        // Each reversed nibble is at most 0xf, so the shift stays within its byte.
        let bytes = _mm256_or_si256(
            _mm256_slli_epi32::<4>(_mm256_shuffle_epi8(rev4, lo)),
            _mm256_shuffle_epi8(rev4, hi),
        );
        let swap = _mm256_setr_epi8(
            3, 2, 1, 0, 7, 6, 5, 4, 11, 10, 9, 8, 15, 14, 13, 12, 3, 2, 1, 0, 7, 6, 5, 4, 11, 10,
            9, 8, 15, 14, 13, 12,
        );
        Self(_mm256_shuffle_epi8(bytes, swap))
    }

    /// Lanes `base[index]` of a table of 256 entries; `self` (the index) is masked to a byte.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn lookup(table: &[u32; 256], index: Self) -> Self {
        let i = _mm256_and_si256(index.0, _mm256_set1_epi32(0xff));
        // SAFETY: every index is below 256, the table's length.
        Self(unsafe { _mm256_i32gather_epi32::<4>(table.as_ptr().cast(), i) })
    }

    /// Lanes `base[index]`.
    ///
    /// # Safety
    /// Every lane of `index` must be in bounds of the allocation behind `base`.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub unsafe fn gather(base: *const u32, index: Self) -> Self {
        // SAFETY: the caller keeps every index in bounds.
        Self(unsafe { _mm256_i32gather_epi32::<4>(base.cast(), index.0) })
    }

    /// `self` where `m` is set, else 0.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn and_mask(self, m: M8) -> Self {
        Self(_mm256_and_si256(self.0, _mm256_castps_si256(m.0)))
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn min(self, b: Self) -> Self {
        Self(_mm256_min_epu32(self.0, b.0))
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn max(self, b: Self) -> Self {
        Self(_mm256_max_epu32(self.0, b.0))
    }

    /// Whether every lane is below `n`.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn all_below(self, n: u32) -> bool {
        n > 0 && self.min(Self::splat(n - 1)).eq(self).bits() == 0xff
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn eq(self, b: Self) -> M8 {
        M8(_mm256_castsi256_ps(_mm256_cmpeq_epi32(self.0, b.0)))
    }

    /// The lanes as floats (exact below 2²⁴).
    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn to_f32(self) -> F8 {
        F8(_mm256_cvtepi32_ps(self.0))
    }

    /// `a` where `m` is set, else `self`.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn blend(self, a: Self, m: M8) -> Self {
        Self(_mm256_blendv_epi8(self.0, a.0, _mm256_castps_si256(m.0)))
    }
}
