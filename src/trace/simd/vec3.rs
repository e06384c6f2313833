//! Three [`F8`]s: eight 3-vectors, one per lane, with glam's `Vec3` operations in glam's order
//! of evaluation, so that a lane computes what the scalar code computes.

use glam::Vec3;

use super::f8::{F8, M8, U8};

/// Eight vectors, one per lane.
#[derive(Clone, Copy)]
pub struct V3 {
    pub x: F8,
    pub y: F8,
    pub z: F8,
}

impl V3 {
    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn splat(v: Vec3) -> Self {
        Self {
            x: F8::splat(v.x),
            y: F8::splat(v.y),
            z: F8::splat(v.z),
        }
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn from_lanes(v: [Vec3; 8]) -> Self {
        Self {
            x: F8::from_array(v.map(|v| v.x)),
            y: F8::from_array(v.map(|v| v.y)),
            z: F8::from_array(v.map(|v| v.z)),
        }
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn to_lanes(self) -> [Vec3; 8] {
        let (x, y, z) = (self.x.to_array(), self.y.to_array(), self.z.to_array());
        std::array::from_fn(|k| Vec3::new(x[k], y[k], z[k]))
    }

    /// Three floats at `base[index + 0..3]` in every lane.
    ///
    /// # Safety
    /// `index + 2` must be in bounds of the allocation behind `base` in every lane.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub unsafe fn gather(base: *const f32, index: U8) -> Self {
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
    pub fn add(self, b: Self) -> Self {
        Self {
            x: self.x.add(b.x),
            y: self.y.add(b.y),
            z: self.z.add(b.z),
        }
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn sub(self, b: Self) -> Self {
        Self {
            x: self.x.sub(b.x),
            y: self.y.sub(b.y),
            z: self.z.sub(b.z),
        }
    }

    /// Component by component.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn mul(self, b: Self) -> Self {
        Self {
            x: self.x.mul(b.x),
            y: self.y.mul(b.y),
            z: self.z.mul(b.z),
        }
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn scale(self, s: F8) -> Self {
        Self {
            x: self.x.mul(s),
            y: self.y.mul(s),
            z: self.z.mul(s),
        }
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn div(self, s: F8) -> Self {
        Self {
            x: self.x.div(s),
            y: self.y.div(s),
            z: self.z.div(s),
        }
    }

    /// In glam's order: `(x·x' + y·y') + z·z'`.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn dot(self, b: Self) -> F8 {
        self.x.mul(b.x).add(self.y.mul(b.y)).add(self.z.mul(b.z))
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn length(self) -> F8 {
        self.dot(self).sqrt()
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn neg(self) -> Self {
        Self {
            x: self.x.neg(),
            y: self.y.neg(),
            z: self.z.neg(),
        }
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn abs(self) -> Self {
        Self {
            x: self.x.abs(),
            y: self.y.abs(),
            z: self.z.abs(),
        }
    }

    /// `a` where `m` is set, else `self`.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn blend(self, a: Self, m: M8) -> Self {
        Self {
            x: self.x.blend(a.x, m),
            y: self.y.blend(a.y, m),
            z: self.z.blend(a.z, m),
        }
    }

    /// `self` where `m` is set, else zero.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn and(self, m: M8) -> Self {
        Self {
            x: self.x.and(m),
            y: self.y.and(m),
            z: self.z.and(m),
        }
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn is_zero(self) -> M8 {
        let zero = F8::splat(0.0);
        self.x.eq(zero).and(self.y.eq(zero)).and(self.z.eq(zero))
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    pub fn is_finite(self) -> M8 {
        self.x
            .is_finite()
            .and(self.y.is_finite())
            .and(self.z.is_finite())
    }
}
