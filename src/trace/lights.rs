//! Lights for next-event estimation.
//!
//! - Delta lights (point, spot, directional) from the scene's OpenGL lights. A light of diffuse
//!   colour `I` acts on the diffuse lobe with incident `π·I·att(d)·spot` (so a Lambertian point
//!   shows exactly OpenGL's `K_d·I·att(d)·cosθ`), and its specular colour acts on the specular
//!   lobe the same way. All delta lights are evaluated at every vertex (OpenGL has at most
//!   eight), with no shadow ray when a light cannot contribute (behind the surface, outside the
//!   spot cone, zero colour). The spot factor is OpenGL's `cos^e` or glTF's smooth cone
//!   ([`SpotCone`]); a directional light's cone (OpenGL applies it to its one direction) is a
//!   constant factor, evaluated once.
//! - Area lights: every emissive triangle, chosen with probability proportional to its power
//!   (`area · π · luminance(E)` per emitting side), sampled uniformly by area.

use std::f32::consts::PI;

use glam::{DMat4, DVec4, Mat4, Vec3};

use super::geometry::{Geometry, Surface};
use crate::scene::{Attenuation, Light, LightSpace, Scene};

pub fn luminance(c: Vec3) -> f32 {
    c.dot(Vec3::new(0.2126, 0.7152, 0.0722))
}

#[derive(Debug, Clone)]
pub enum DeltaKind {
    /// A light at `position / w`: `w = 1`, except for a light farther than [`FAR_LIGHT`] (up to
    /// f32's largest number over its smallest, 1e83), held as its homogeneous position scaled to
    /// a largest coordinate of 1, so that it still lights the scene from where it is.
    Point {
        position: Vec3,
        w: f32,
        attenuation: Attenuation,
        spot: Option<SpotCone>,
    },
    /// `direction` points towards the light; `spot` is its cone's factor for that direction
    /// (1 without a cone).
    Directional { direction: Vec3, spot: f32 },
}

/// A spot's cone in world space: unit axis, `cos cutoff` and the falloff inside it.
#[derive(Debug, Clone, Copy)]
pub struct SpotCone {
    pub direction: Vec3,
    pub cos_cutoff: f32,
    pub falloff: ConeFalloff,
}

#[derive(Debug, Clone, Copy)]
pub enum ConeFalloff {
    /// OpenGL: `(cos θ)^e` inside the cutoff, 0 outside.
    Exponent(f32),
    /// glTF: `t²`, `t = clamp((cos θ − cos cutoff) · scale, 0, 1)`.
    Smooth { scale: f32 },
}

impl SpotCone {
    fn from_light(l: &Light, direction: Vec3) -> Self {
        let falloff = match l.spot.smooth_cone() {
            Some((_, scale)) => ConeFalloff::Smooth {
                scale: scale as f32,
            },
            None => ConeFalloff::Exponent(l.spot.exponent),
        };
        Self {
            direction,
            cos_cutoff: l.spot.cutoff_deg.to_radians().cos(),
            falloff,
        }
    }

    /// The factor for light leaving along `-wi` (`wi` towards the light).
    pub fn factor(&self, wi: Vec3) -> f32 {
        let c = (-wi).dot(self.direction);
        match self.falloff {
            ConeFalloff::Exponent(_) if c < self.cos_cutoff => 0.0,
            ConeFalloff::Exponent(e) => c.max(0.0).powf(e),
            ConeFalloff::Smooth { scale } => {
                let t = ((c - self.cos_cutoff) * scale).clamp(0.0, 1.0);
                t * t
            }
        }
    }
}

#[derive(Debug, Clone)]
pub struct DeltaLight {
    pub kind: DeltaKind,
    /// `π·I_d` and `π·I_s`.
    pub diffuse: Vec3,
    pub specular: Vec3,
    pub ambient: Vec3,
}

/// What a delta light delivers to a point: direction, distance (infinite for directional
/// lights) and incident strength for the diffuse and specular lobes.
pub struct Incident {
    pub wi: Vec3,
    pub dist: f32,
    pub diffuse: Vec3,
    pub specular: Vec3,
}

impl DeltaLight {
    /// OpenGL's distance and spot factor towards `p`, and the direction to the light.
    pub fn factor(&self, p: Vec3) -> (Vec3, f32, f32) {
        match &self.kind {
            DeltaKind::Directional { direction, spot } => (*direction, f32::INFINITY, *spot),
            DeltaKind::Point {
                position,
                w,
                attenuation,
                spot,
            } => {
                // `w = 1` for all but far lights, and then this is `position - p` exactly.
                let Some((wi, len)) = direction_and_length(*position - p * *w) else {
                    return (Vec3::ZERO, 0.0, 0.0);
                };
                // Held finite, so that a zero attenuation coefficient times it stays zero.
                let d = (len / *w).min(f32::MAX);
                let mut f = attenuation.factor(d);
                if let Some(cone) = spot {
                    f *= cone.factor(wi);
                }
                (wi, d, if f.is_finite() { f.max(0.0) } else { 0.0 })
            }
        }
    }

    pub fn incident(&self, p: Vec3) -> Option<Incident> {
        let (wi, dist, f) = self.factor(p);
        (f > 0.0).then(|| Incident {
            wi,
            dist,
            diffuse: self.diffuse * f,
            specular: self.specular * f,
        })
    }
}

/// Point lights farther from the origin than this are held in homogeneous form.
pub const FAR_LIGHT: f64 = 1e30;

/// `v`'s unit direction and its length (possibly infinite), for any finite `v` but zero: lengths
/// whose square leaves f32's normal range are found from `v` scaled to a largest component of 1.
fn direction_and_length(v: Vec3) -> Option<(Vec3, f32)> {
    let l2 = v.length_squared();
    if (f32::MIN_POSITIVE..=f32::MAX).contains(&l2) {
        let d = l2.sqrt();
        return Some((v / d, d));
    }
    let s = v.abs().max_element();
    if !(s > 0.0 && s.is_finite()) {
        return None;
    }
    let u = v / s;
    let lu = u.length();
    Some((u / lu, s * lu))
}

/// A light's kind in world space, from its homogeneous position in `f64` (a direction of
/// 1e-30 has a square below f32's smallest number, and a position `xyz / w` may exceed its
/// largest).
fn world_kind(light: &Light, view: Mat4) -> WorldKind {
    let m = match light.space {
        LightSpace::World => DMat4::IDENTITY,
        LightSpace::Eye => view.as_dmat4().inverse(),
    };
    let p = m * light.position.as_dvec4();
    let scaled = |v: DVec4| v / v.abs().max_element();
    if p.w == 0.0 {
        let d = scaled(p).truncate().normalize_or_zero();
        return WorldKind::Directional(d.as_vec3());
    }
    let position = p.truncate() / p.w;
    if position.abs().max_element() <= FAR_LIGHT {
        return WorldKind::Point(position.as_vec3(), 1.0);
    }
    // Far: `(position, 1)` scaled to a largest coordinate of 1; `w` kept a normal f32 number.
    let q = scaled(position.extend(1.0));
    WorldKind::Point(q.truncate().as_vec3(), (q.w as f32).max(f32::MIN_POSITIVE))
}

/// A direction towards the light, or a point light's `position` and `w` of [`DeltaKind::Point`].
enum WorldKind {
    Directional(Vec3),
    Point(Vec3, f32),
}

#[derive(Debug, Clone)]
pub struct AreaSample {
    pub wi: Vec3,
    /// The sampled point on the light.
    pub point: Vec3,
    pub le: Vec3,
    /// Solid-angle pdf at the shading point, light selection included.
    pub pdf: f32,
}

pub struct Lights {
    pub delta: Vec<DeltaLight>,
    /// Emissive triangles (BVH indices) and their cumulative selection distribution.
    emissive: Vec<u32>,
    cdf: Vec<f32>,
    /// Area pdf per BVH triangle (selection probability over area); empty without emission.
    area_pdf: Vec<f32>,
}

impl Lights {
    pub fn new(scene: &Scene, geometry: &Geometry) -> Self {
        let view: Mat4 = scene.camera.view();
        let delta = scene
            .enabled_lights()
            .filter(|l| {
                l.diffuse != Vec3::ZERO || l.specular != Vec3::ZERO || l.ambient != Vec3::ZERO
            })
            .map(|l| {
                let r = l.in_world(view);
                let cone = l
                    .spot
                    .is_spot()
                    .then(|| SpotCone::from_light(l, r.spot_direction));
                let kind = match world_kind(l, view) {
                    WorldKind::Directional(direction) => DeltaKind::Directional {
                        direction,
                        spot: cone.map_or(1.0, |c| c.factor(direction)),
                    },
                    WorldKind::Point(position, w) => DeltaKind::Point {
                        position,
                        w,
                        attenuation: l.attenuation,
                        spot: cone,
                    },
                };
                DeltaLight {
                    kind,
                    diffuse: PI * l.diffuse.max(Vec3::ZERO),
                    specular: PI * l.specular.max(Vec3::ZERO),
                    ambient: l.ambient,
                }
            })
            .collect();
        let mut emissive = Vec::new();
        let mut power = Vec::new();
        for (i, t) in geometry.tris.iter().enumerate() {
            let emit = |front| luminance(geometry.mean_emission(i as u32, front));
            let w = t.area * PI * (emit(true) + emit(false));
            if w > 0.0 && w.is_finite() {
                emissive.push(i as u32);
                power.push(w as f64);
            }
        }
        let total: f64 = power.iter().sum();
        let mut area_pdf = Vec::new();
        let mut cdf = Vec::with_capacity(power.len());
        if !emissive.is_empty() {
            area_pdf = vec![0.0; geometry.tris.len()];
            let mut acc = 0.0;
            for (&i, &w) in emissive.iter().zip(&power) {
                acc += w;
                cdf.push((acc / total) as f32);
                area_pdf[i as usize] = (w / total / geometry.tris[i as usize].area as f64) as f32;
            }
        }
        Self {
            delta,
            emissive,
            cdf,
            area_pdf,
        }
    }

    pub fn has_area(&self) -> bool {
        !self.emissive.is_empty()
    }

    /// Picks an emissive triangle by power (no search with one): its BVH index, and `u0`
    /// rescaled within its slice of the distribution, free to be used again.
    pub fn pick(&self, u0: f32) -> (u32, f32) {
        let (k, u0) = if self.emissive.len() == 1 {
            (0, u0)
        } else {
            let k = self
                .cdf
                .partition_point(|&c| c <= u0)
                .min(self.emissive.len() - 1);
            let lo = if k == 0 { 0.0 } else { self.cdf[k - 1] };
            let width = self.cdf[k] - lo;
            let r = if width > 0.0 { (u0 - lo) / width } else { 0.5 };
            (k, r.clamp(0.0, 1.0 - f32::EPSILON / 2.0))
        };
        (self.emissive[k], u0)
    }

    /// The emissive triangles (BVH indices) and their cumulative selection distribution.
    pub fn selection(&self) -> (&[u32], &[f32]) {
        (&self.emissive, &self.cdf)
    }

    /// Selection probability over area per BVH triangle; empty without emissive triangles.
    pub fn area_pdf_table(&self) -> &[f32] {
        &self.area_pdf
    }

    /// Picks an emissive triangle by power (no search with one) and a point on it, as seen from
    /// `p`. `u[0]` chooses the triangle and is then rescaled within its slice of the
    /// distribution, so one stratified 2D sample covers all the emitters at once.
    pub fn sample_area(&self, geo: &Geometry, p: Vec3, u: [f32; 2]) -> Option<AreaSample> {
        let (prim, u0) = self.pick(u[0]);
        let u = [u0, u[1]];
        let tri = &geo.tris[prim as usize];
        let su = u[0].sqrt();
        let b = [1.0 - su, u[1] * su, 0.0];
        let b = [b[0], b[1], (1.0 - b[0] - b[1]).max(0.0)];
        let x = b[0] * tri.p[0] + b[1] * tri.p[1] + b[2] * tri.p[2];
        let v = x - p;
        let d2 = v.length_squared();
        let dist = d2.sqrt();
        if dist.is_nan() || dist <= 0.0 {
            return None;
        }
        let wi = v * (1.0 / dist);
        let cos_l = tri.ng.dot(-wi);
        let le = geo.emission_at(prim, b, cos_l > 0.0);
        if le == Vec3::ZERO || cos_l == 0.0 {
            return None;
        }
        let pdf = self.area_pdf[prim as usize] * d2 / cos_l.abs();
        (pdf.is_finite() && pdf > 0.0).then_some(AreaSample {
            wi,
            point: x,
            le,
            pdf,
        })
    }

    /// Solid-angle pdf with which [`Lights::sample_area`] would pick the point `s` hit from a
    /// vertex at distance `s.t` along `dir`.
    pub fn area_pdf(&self, geo: &Geometry, s: &Surface, dir: Vec3) -> f32 {
        let Some(&per_area) = self.area_pdf.get(s.prim as usize) else {
            return 0.0;
        };
        let tri = &geo.tris[s.prim as usize];
        let cos_l = tri.ng.dot(dir).abs();
        if per_area == 0.0 || cos_l == 0.0 {
            return 0.0;
        }
        per_area * s.t * s.t / cos_l
    }
}
