//! Eight `f32` lanes in one AVX register, for the ray-packet traversal ([`super::packet`]).
//! Every method carries `#[target_feature(enable = "avx")]`, so the types can only be used from
//! functions compiled for AVX, where each method inlines to one or two instructions.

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
}
