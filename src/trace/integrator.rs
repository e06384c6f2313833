//! Unidirectional path tracing with next-event estimation (Kajiya 1986; Veach 1997).
//!
//! `max_depth` counts path segments from the camera, as Mitsuba 3 does: 1 shows only emitters
//! seen directly, 2 is direct lighting only, `D` allows `D − 1` scattering vertices. At each
//! vertex every delta light is connected (one shadow ray each, none when the light cannot
//! contribute), one emissive triangle is sampled by power, and the BSDF is sampled to continue;
//! emission found by BSDF sampling and by light sampling are combined with the power heuristic.
//! Russian roulette (Mitsuba's rule: from the fifth scattering vertex on, continue with
//! probability `min(max(throughput), 0.95)`) leaves the expected image unchanged.

use glam::Vec3;

use super::accel::Hit;
use super::accel::triangle::offset_ray_origin;
use super::geometry::Geometry;
use super::lights::Lights;
use super::sampler::Sampler;
use super::uvs::Cone;
use crate::scene::Scene;

/// pbrt's shadow-ray shortening, relative to the distance between offset end points.
pub(super) const SHADOW_EPSILON: f32 = 1e-4;
/// First scattering vertex subject to Russian roulette.
pub(super) const RR_DEPTH: u32 = 5;

pub struct Integrator<'a> {
    pub geo: &'a Geometry,
    pub lights: &'a Lights,
    pub max_depth: u32,
    pub keep_ambient: bool,
    pub global_ambient: Vec3,
    pub lighting: bool,
    pub background: Vec3,
    pub eye: Vec3,
    /// A pixel's spread angle (radians, about): the ray cone that picks texture mip levels.
    pub spread: f32,
}

/// One camera path's contributions and first-hit AOVs.
#[derive(Debug, Clone, Copy, Default)]
pub struct PathSample {
    pub radiance: Vec3,
    /// Emission seen directly plus direct lighting at the first vertex.
    pub direct: Vec3,
    pub albedo: Vec3,
    pub normal: Vec3,
    /// World-space first hit.
    pub position: Vec3,
    pub depth: f32,
    pub hit: bool,
    pub rays: u32,
}

fn power_heuristic(a: f32, b: f32) -> f32 {
    let (a2, b2) = (a * a, b * b);
    if a2.is_infinite() {
        1.0
    } else if a2 + b2 > 0.0 {
        a2 / (a2 + b2)
    } else {
        0.0
    }
}

impl<'a> Integrator<'a> {
    pub fn new(
        scene: &Scene,
        geo: &'a Geometry,
        lights: &'a Lights,
        max_depth: u32,
        keep_ambient: bool,
    ) -> Self {
        Self {
            geo,
            lights,
            max_depth,
            keep_ambient,
            global_ambient: scene.light_model.ambient,
            lighting: scene.light_model.lighting,
            background: scene.settings.background.truncate(),
            eye: scene.camera.eye(),
            spread: {
                let s = &scene.settings;
                let proj = scene.camera.projection(s.aspect());
                2.0 / (proj.y_axis.y.abs() * s.height.max(1) as f32)
            },
        }
    }

    /// Traces one camera path whose first hit is already known (traced in a packet);
    /// `sampler` has already given the pixel position.
    pub fn trace_from(
        &self,
        mut o: Vec3,
        mut d: Vec3,
        first: Option<Hit>,
        sampler: &mut Sampler,
    ) -> PathSample {
        let geo = self.geo;
        let mut first = Some(first);
        let mut out = PathSample::default();
        let mut beta = Vec3::ONE;
        // Solid-angle pdf of the BSDF sample that produced the current ray (none for camera rays).
        let mut prev_pdf: Option<f32> = None;
        let mut depth = 1;
        // Distance along the path so far: the ray cone's width is `spread` times it.
        let mut travelled = 0.0f32;
        loop {
            out.rays += 1;
            let hit = match first.take() {
                Some(known) => known,
                None => geo.closest_hit(o, d, f32::INFINITY),
            };
            let Some(hit) = hit else {
                if depth == 1 {
                    out.radiance = self.background;
                    out.direct = self.background;
                }
                break;
            };
            let s = geo.surface(&hit, d);
            travelled += hit.t;
            let colored = geo
                .colors
                .as_ref()
                .and_then(|c| c.at(s.object, s.front, hit.prim, hit.b));
            let cone = Cone {
                width: self.spread * travelled,
                dir: d,
            };
            let textured = geo.textures.as_ref().and_then(|_| {
                let material = colored.as_ref().map(|c| &c.material);
                geo.textured(&s, &hit, geo.lod(hit.prim, cone), material)
            });
            // Camera rays see emission filtered by their cone; other rays meet it unfiltered,
            // as light samples do (see `super::emission`).
            let le = geo.emitted(&s, hit.b, (depth == 1).then_some(cone));
            let bsdf = match (&textured, &colored) {
                (Some(t), _) => &t.bsdf,
                (None, Some(c)) => &c.bsdf,
                (None, None) => geo.bsdf(&s),
            };
            if depth == 1 {
                out.hit = true;
                out.normal = s.ns;
                out.position = s.p;
                out.depth = (s.p - self.eye).length();
                out.albedo = if bsdf.is_black() { le } else { bsdf.albedo() };
                if !self.lighting {
                    // OpenGL shows the current colour unlit: the vertex colour where there is
                    // one, else the front diffuse colour.
                    let color = geo.colors.as_ref().and_then(|c| c.color(hit.prim, hit.b));
                    out.radiance = match (&textured, color) {
                        (Some(t), _) => t.bsdf.kd,
                        (None, Some(c)) => c.truncate(),
                        (None, None) => geo.faces[s.object as usize].front.kd,
                    };
                    out.direct = out.radiance;
                    break;
                }
            }
            if le != Vec3::ZERO {
                let w = match prev_pdf {
                    None => 1.0,
                    Some(pdf) => power_heuristic(pdf, self.lights.area_pdf(geo, &s, d)),
                };
                let c = beta * le * w;
                out.radiance += c;
                if depth <= 2 {
                    out.direct += c;
                }
            }
            if depth >= self.max_depth || bsdf.is_black() {
                break;
            }
            // Every vertex owns the same four dimensions, so every path uses the same layout;
            // a dimension this vertex will not use is skipped rather than computed.
            let u_light = if self.lights.has_area() {
                sampler.next_2d()
            } else {
                sampler.skip();
                [0.0; 2]
            };
            let u_lobe = if bsdf.has_specular() {
                sampler.next_1d()
            } else {
                sampler.skip();
                0.0
            };
            let u_bsdf = sampler.next_2d();
            let u_rr = if depth >= RR_DEPTH {
                sampler.next_1d()
            } else {
                sampler.skip();
                0.0
            };
            let wo = -d;
            let n = s.ns;
            let mut direct = Vec3::ZERO;
            // Every ray leaving this vertex passes `usable`, so it leaves on the side of `ng`:
            // one offset origin serves them all.
            let outside = offset_ray_origin(s.p, s.err, s.ng, s.ng);
            let usable = |w: Vec3| w.dot(s.ng) > 0.0 && w.dot(n) > 0.0;

            if depth == 1 && self.keep_ambient {
                let ka = geo.ambient(&s);
                let mut amb = self.global_ambient;
                for l in &self.lights.delta {
                    amb += l.ambient * l.factor(s.p).2;
                }
                direct += ka * amb;
            }
            for light in &self.lights.delta {
                let Some(inc) = light.incident(s.p) else {
                    continue;
                };
                if !usable(inc.wi) {
                    continue;
                }
                let (fd, fs) = bsdf.eval(n, wo, inc.wi);
                let c = (fd * inc.diffuse + fs * inc.specular) * inc.wi.dot(n);
                if c == Vec3::ZERO {
                    continue;
                }
                let po = outside;
                let t_max = if inc.dist.is_finite() {
                    (inc.dist - (po - s.p).length()) * (1.0 - SHADOW_EPSILON)
                } else {
                    f32::INFINITY
                };
                out.rays += 1;
                if !geo.occluded(po, inc.wi, t_max) {
                    direct += c;
                }
            }
            if self.lights.has_area()
                && let Some(ls) = self.lights.sample_area(geo, s.p, u_light)
                && usable(ls.wi)
            {
                let (fd, fs) = bsdf.eval(n, wo, ls.wi);
                let f = fd + fs;
                if f != Vec3::ZERO {
                    let po = outside;
                    let v = ls.point - po;
                    let dist = v.length();
                    let inv_dist = 1.0 / dist;
                    let w = power_heuristic(ls.pdf, bsdf.pdf(n, wo, ls.wi));
                    out.rays += 1;
                    if dist > 0.0 && !geo.occluded(po, v * inv_dist, dist * (1.0 - SHADOW_EPSILON))
                    {
                        direct += f * ls.le * (ls.wi.dot(n) * w / ls.pdf);
                    }
                }
            }
            out.radiance += beta * direct;
            if depth == 1 {
                out.direct += beta * direct;
            }

            let Some(bs) = bsdf.sample(n, wo, u_lobe, u_bsdf) else {
                break;
            };
            if !usable(bs.wi) {
                break;
            }
            beta *= bs.weight;
            if !beta.is_finite() || beta == Vec3::ZERO {
                break;
            }
            if depth >= RR_DEPTH {
                let q = beta.max_element().min(0.95);
                if u_rr >= q {
                    break;
                }
                beta /= q;
            }
            prev_pdf = Some(bs.pdf);
            o = outside;
            d = bs.wi;
            depth += 1;
        }
        out
    }
}
