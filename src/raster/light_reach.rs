//! Which lights can reach an object: a spotlight whose cone misses the object's bounding
//! sphere contributes exactly nothing to any of its vertices or pixels (its factor is 0, and
//! so is its ambient term), so the object's draw loops over only the lights that pass. Each
//! object gets a contiguous run of the lights buffer: the scene's lights in their order first
//! (the run of every object that all lights reach), then each distinct subset once, in the
//! same order, so the sum over lights adds the same terms in the same order as before and the
//! image does not change by a bit.
//!
//! The test reads the light as the shader does (its packed `f32` row) and errs towards
//! keeping a light: a margin in the cosine and in the sphere's radius covers the shader's
//! `f32` rounding of positions and directions.

use std::collections::HashMap;

use glam::{DMat4, DVec3, Vec3};

use super::gpu_scene::LIGHT_FLOATS;
use crate::scene::Mesh;

/// Slack on the cone's cosine: far above the shader's `f32` error in `dot(-l, spot)`.
const COS_MARGIN: f64 = 1e-4;
/// Slack on the sphere's radius, relative to its distance from the eye and its size: far
/// above the `f32` error of the eye-space positions the shader lights.
const RADIUS_MARGIN: f64 = 1e-5;

/// A mesh's axis-aligned bounds in model space: `(min, max)` of every position; `None` for a
/// mesh without positions or with a non-finite one.
pub fn model_bounds(mesh: &Mesh) -> Option<(Vec3, Vec3)> {
    let first = *mesh.positions.first()?;
    let (lo, hi) = mesh
        .positions
        .iter()
        .fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p)));
    (lo.is_finite() && hi.is_finite()).then_some((lo, hi))
}

/// A sphere in eye space that holds every point of an object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    pub center: DVec3,
    pub radius: f64,
}

impl Sphere {
    /// The eye-space sphere around model-space `bounds` under `modelview`: centred on the
    /// box's mapped centre, through the farthest mapped corner (the mapped box is the convex
    /// hull of its corners), plus the rounding margin.
    pub fn around(bounds: (Vec3, Vec3), modelview: DMat4) -> Option<Self> {
        let (lo, hi) = (bounds.0.as_dvec3(), bounds.1.as_dvec3());
        let center = modelview.transform_point3((lo + hi) * 0.5);
        let radius = (0..8)
            .map(|k| {
                let pick = |bit: usize, lo: f64, hi: f64| if k >> bit & 1 == 0 { lo } else { hi };
                let corner = DVec3::new(
                    pick(0, lo.x, hi.x),
                    pick(1, lo.y, hi.y),
                    pick(2, lo.z, hi.z),
                );
                modelview.transform_point3(corner).distance(center)
            })
            .fold(0.0, f64::max);
        Self::with_margin(center, radius)
    }

    /// The sphere at `center` through `radius`, plus the rounding margin; `None` when not
    /// finite.
    pub fn with_margin(center: DVec3, radius: f64) -> Option<Self> {
        let radius = radius + RADIUS_MARGIN * (center.length() + radius);
        (center.is_finite() && radius.is_finite()).then_some(Self { center, radius })
    }
}

/// True for a point spotlight (one packed row, w = 1, with a cone): the only light whose
/// reach depends on where the object is, so the only one [`reaches`] needs a sphere for.
pub fn needs_sphere(light: &[f32]) -> bool {
    light[3] == 1.0 && light[19] > -1.0
}

/// False only when the light (one packed row, see [`super::gpu_scene::pack_lights`]) has a
/// cone that no point of `sphere` lies in, beyond the margins: then its factor is 0 at every
/// vertex and pixel of the object. A directional spotlight's cone is tested on its direction
/// alone (OpenGL applies it whatever `w`), so it needs no sphere; a point light without one
/// (`None`: bounds unknown, or positions the shader may extrapolate) is kept.
pub fn reaches(light: &[f32], sphere: Option<Sphere>) -> bool {
    let v = |k: usize| DVec3::new(light[k] as f64, light[k + 1] as f64, light[k + 2] as f64);
    let (position, w) = (v(0), light[3] as f64);
    let (axis, cos_cutoff) = (v(16), light[19] as f64);
    if cos_cutoff <= -1.0 {
        return true; // no cone (-2): every direction passes
    }
    let axis = axis.normalize_or_zero();
    let closest_cos = if w == 0.0 {
        // The shader's l is the direction as sent.
        (-position).dot(axis)
    } else if w != 1.0 {
        return true; // beyond 1e30, in homogeneous form: not worth the care
    } else {
        let Some(s) = sphere else { return true };
        let to_center = s.center - position;
        let distance = to_center.length();
        if !distance.is_finite() || distance <= s.radius {
            return true; // the light is inside (or on) the sphere
        }
        // The smallest angle between the axis and a ray from the light to a point of the
        // sphere: the centre's angle less the sphere's angular radius.
        let angle = (to_center.dot(axis) / distance).clamp(-1.0, 1.0).acos();
        let half_width = (s.radius / distance).asin();
        if angle <= half_width {
            1.0
        } else {
            (angle - half_width).cos()
        }
    };
    // NaN (from a non-finite light) keeps the light.
    closest_cos.is_nan() || closest_cos >= cos_cutoff - COS_MARGIN
}

/// Rows a run starts at a multiple of: 8 rows of 96 bytes are 768 bytes, a multiple of every
/// `minUniformBufferOffsetAlignment` Vulkan allows (a power of two up to 256), so a uniform
/// window can be bound at any run (the UNIFORM_LIGHTS variants).
pub const RUN_ALIGN_ROWS: usize = 8;

/// The lights buffer with a run for each object: `lights` (packed rows, the scene's enabled
/// lights in order) first, then every distinct proper subset that some object needs, each
/// from a multiple of [`RUN_ALIGN_ROWS`] on (zero rows between).
#[derive(Debug, Default)]
pub struct LightRuns {
    /// Packed rows, [`LIGHT_FLOATS`] each.
    pub words: Vec<f32>,
    /// The scene's lights: the rows the buffer starts with.
    scene_lights: usize,
    /// Subsets already added, by the indices they hold: their first row.
    added: HashMap<Vec<u32>, u32>,
}

impl LightRuns {
    pub fn new(lights: &[f32]) -> Self {
        Self {
            words: lights.to_vec(),
            scene_lights: lights.len() / LIGHT_FLOATS,
            added: HashMap::new(),
        }
    }

    /// The scene's indices of the lights that `keep` passes, in order.
    pub fn kept(&self, keep: impl Fn(&[f32]) -> bool) -> Vec<u32> {
        (0..self.scene_lights as u32)
            .filter(|&i| keep(&self.words[i as usize * LIGHT_FLOATS..][..LIGHT_FLOATS]))
            .collect()
    }

    /// The run `(first, count)` of the scene's lights `kept` (indices, in order, e.g. from
    /// [`LightRuns::kept`]).
    pub fn run_of(&mut self, kept: &[u32]) -> (u32, u32) {
        let n = self.scene_lights;
        let count = kept.len() as u32;
        if kept.len() == n || kept.is_empty() {
            return (0, count);
        }
        if let Some(&first) = self.added.get(kept) {
            return (first, count);
        }
        let rows = (self.words.len() / LIGHT_FLOATS).next_multiple_of(RUN_ALIGN_ROWS);
        self.words.resize(rows * LIGHT_FLOATS, 0.0);
        let first = rows as u32;
        for &i in kept {
            let row = i as usize * LIGHT_FLOATS;
            self.words.extend_from_within(row..row + LIGHT_FLOATS);
        }
        self.added.insert(kept.to_vec(), first);
        (first, count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A packed row: a spotlight at `position` (w = 1) or towards it (w = 0) along `axis`.
    fn spot(position: [f32; 4], axis: [f32; 3], cutoff_deg: f64) -> Vec<f32> {
        let mut row = vec![0.0; LIGHT_FLOATS];
        row[..4].copy_from_slice(&position);
        row[16..19].copy_from_slice(&axis);
        row[19] = cutoff_deg.to_radians().cos() as f32;
        row
    }

    fn unit_sphere_at(z: f64) -> Option<Sphere> {
        Some(Sphere {
            center: DVec3::new(0.0, 0.0, z),
            radius: 1.0,
        })
    }

    #[test]
    fn a_cone_that_points_away_misses_and_one_that_grazes_reaches() {
        // Light at the origin, sphere of radius 1 at distance 5 down -z: its angular radius
        // is asin(1/5) = 11.54°.
        let at = [0.0, 0.0, 0.0, 1.0];
        assert!(!reaches(
            &spot(at, [0.0, 0.0, 1.0], 30.0),
            unit_sphere_at(-5.0)
        ));
        assert!(reaches(
            &spot(at, [0.0, 0.0, -1.0], 1.0),
            unit_sphere_at(-5.0)
        ));
        // Axis 40° off the centre: a 28° cone misses (28 + 11.54 < 40), 29° reaches.
        let a = 40f32.to_radians();
        let axis = [a.sin(), 0.0, -a.cos()];
        assert!(!reaches(&spot(at, axis, 28.0), unit_sphere_at(-5.0)));
        assert!(reaches(&spot(at, axis, 29.0), unit_sphere_at(-5.0)));
    }

    #[test]
    fn lights_without_a_cone_or_inside_the_sphere_always_reach() {
        let mut no_cone = spot([0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 1.0], 180.0);
        no_cone[19] = -2.0;
        assert!(reaches(&no_cone, unit_sphere_at(-5.0)));
        let inside = spot([0.0, 0.0, -5.5, 1.0], [0.0, 0.0, 1.0], 5.0);
        assert!(reaches(&inside, unit_sphere_at(-5.0)));
        // Unknown bounds keep a point spotlight; a directional one is judged alone.
        assert!(reaches(
            &spot([0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 1.0], 30.0),
            None
        ));
        assert!(!reaches(
            &spot([0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 1.0], 30.0),
            None
        ));
        assert!(reaches(
            &spot([0.0, 0.0, 1.0, 0.0], [0.0, 0.0, -1.0], 30.0),
            None
        ));
    }

    #[test]
    fn the_sphere_holds_every_transformed_corner() {
        let bounds = (Vec3::new(-1.0, 0.0, 2.0), Vec3::new(3.0, 1.0, 2.5));
        let mv = DMat4::from_scale_rotation_translation(
            DVec3::new(2.0, 0.5, 3.0),
            glam::DQuat::from_rotation_y(0.7) * glam::DQuat::from_rotation_x(-0.3),
            DVec3::new(4.0, -1.0, -20.0),
        );
        let s = Sphere::around(bounds, mv).expect("finite");
        for k in 0..8 {
            let pick = |bit: usize, lo: f32, hi: f32| if k >> bit & 1 == 0 { lo } else { hi };
            let (lo, hi) = bounds;
            let corner = Vec3::new(
                pick(0, lo.x, hi.x),
                pick(1, lo.y, hi.y),
                pick(2, lo.z, hi.z),
            );
            let d = mv.transform_point3(corner.as_dvec3()) - s.center;
            assert!(d.length() <= s.radius, "corner {k} outside");
        }
    }

    #[test]
    fn runs_share_the_full_list_and_each_distinct_subset() {
        let rows: Vec<f32> = (0..4).flat_map(|i| vec![i as f32; LIGHT_FLOATS]).collect();
        let mut runs = LightRuns::new(&rows);
        let mut run = |keep: &dyn Fn(&[f32]) -> bool| {
            let kept = runs.kept(keep);
            runs.run_of(&kept)
        };
        assert_eq!(run(&|_| true), (0, 4));
        assert_eq!(run(&|_| false), (0, 0));
        let odd = |r: &[f32]| r[0] as u32 % 2 == 1;
        assert_eq!(run(&odd), (8, 2));
        assert_eq!(run(&odd), (8, 2));
        assert_eq!(run(&|r| r[0] == 2.0), (16, 1));
        // Each run from a multiple of 8 rows, zero rows between.
        let firsts: Vec<f32> = runs.words.chunks(LIGHT_FLOATS).map(|r| r[0]).collect();
        let mut expected = vec![0.0; 17];
        expected[..4].copy_from_slice(&[0.0, 1.0, 2.0, 3.0]);
        expected[8..10].copy_from_slice(&[1.0, 3.0]);
        expected[16] = 2.0;
        assert_eq!(firsts, expected);
    }
}
