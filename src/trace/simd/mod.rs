//! SIMD types over the eight lanes of one AVX register, for the ray packets and small-scene
//! tests of [`super::accel`] and the eight-path integrator of [`super::lanes`]: [`F8`], [`M8`]
//! and [`U8`] (one value per lane) and [`V3`] (one 3-vector per lane, in glam's order of
//! evaluation).

mod f8;
mod vec3;

pub use f8::{F8, M8, U8};
pub use vec3::V3;
