//! A cone holding a set of directions, the bound both per-cluster tests use: a cluster's
//! vertex normals (lights behind it, `cluster_lights`) and its face normals (faces turned
//! away from the eye, `culled_clusters`).

use glam::DVec3;

/// A cone holding a set of directions: its unit axis and half angle (< 90°).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cone {
    pub axis: DVec3,
    pub half_angle: f64,
}

impl Cone {
    /// The cone around the mean of the unit directions of `normals` (zero vectors add
    /// nothing to a positive combination and are skipped), or `None` when the directions do
    /// not fit in one narrower than a half space, or one is not finite.
    pub fn around(normals: impl Iterator<Item = DVec3> + Clone) -> Option<Self> {
        let mut sum = DVec3::ZERO;
        for n in normals.clone() {
            if !n.is_finite() {
                return None;
            }
            sum += n.normalize_or_zero();
        }
        let axis = sum.try_normalize()?;
        // The widest direction has the least cosine: one arccosine for the cone.
        let mut least: f64 = 1.0;
        for n in normals {
            if let Some(u) = n.try_normalize() {
                least = least.min(u.dot(axis));
            }
        }
        let half_angle = least.clamp(-1.0, 1.0).acos();
        (half_angle < std::f64::consts::FRAC_PI_2).then_some(Self { axis, half_angle })
    }
}
