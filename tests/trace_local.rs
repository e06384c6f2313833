//! Local vs global: with direct lighting only (max_depth 2), no occluders and K_s = 0, the path
//! tracer's image equals OpenGL's lighting equation without its ambient terms, evaluated here
//! by hand in f64 per pixel (box-filtered on a 12x12 grid). Every light kind takes part: a point
//! light with attenuation, a spot, a directional light, and an eye-space (miner's lamp) light.

#[path = "trace_support/mod.rs"]
mod common;

use common::*;
use glam::{DVec3, DVec4, Vec3, Vec4};
use illum::scene::{Attenuation, Camera, Light, LightSpace, Scene, Spot};
use illum::trace::{TraceOptions, render};

fn scene() -> Scene {
    let cam = Camera::LookAt {
        eye: Vec3::new(0.5, 2.5, 3.0),
        target: Vec3::new(0.0, 0.0, 0.0),
        up: Vec3::Y,
        fovy_deg: 45.0,
        near: 0.1,
        far: 20.0,
    };
    let mut s = empty_scene(32, 24, cam);
    s.light_model.ambient = Vec3::splat(0.2);
    let mut m = lambert(Vec3::new(0.7, 0.5, 0.3), Vec3::new(0.02, 0.01, 0.0));
    m.ambient = Vec3::splat(0.3);
    s.objects.push(object("plane", floor(40.0, 0.0), m));
    s.lights.push(Light {
        ambient: Vec3::splat(0.1),
        diffuse: Vec3::new(0.8, 0.7, 0.6),
        position: Vec4::new(-0.5, 1.0, 0.5, 1.0),
        attenuation: Attenuation {
            constant: 1.0,
            linear: 0.2,
            quadratic: 0.3,
        },
        ..Light::default()
    });
    s.lights.push(Light {
        diffuse: Vec3::new(0.3, 0.6, 0.9),
        position: Vec4::new(0.8, 1.5, -0.3, 1.0),
        spot: Spot {
            direction: Vec3::new(-0.3, -1.0, 0.1),
            cutoff_deg: 35.0,
            exponent: 6.0,
            ..Spot::default()
        },
        ..Light::default()
    });
    s.lights.push(Light {
        diffuse: Vec3::splat(0.25),
        position: Vec4::new(0.3, 1.0, 0.6, 0.0),
        ..Light::default()
    });
    s.lights.push(Light {
        diffuse: Vec3::splat(0.2),
        ambient: Vec3::splat(0.05),
        position: Vec4::new(0.2, 0.3, 0.0, 1.0),
        space: LightSpace::Eye,
        ..Light::default()
    });
    s
}

/// OpenGL's per-pixel lighting of the plane in f64: emission + Σ att·spot·K_d·I_d·max(n·L, 0),
/// plus the ambient terms when `ambient`.
fn local_reference(s: &Scene, ambient: bool) -> Vec<DVec3> {
    let (w, h) = (s.settings.width, s.settings.height);
    let view = s.camera.view().as_dmat4();
    let inv = (s.camera.projection(s.settings.aspect()).as_dmat4() * view).inverse();
    let m = &s.objects[0].material.front;
    let (kd, ka, ke) = (
        m.diffuse.as_dvec3(),
        m.ambient.as_dvec3(),
        m.emission.as_dvec3(),
    );
    let n = DVec3::Y;
    let shade = |p: DVec3| {
        let mut c = ke;
        if ambient {
            c += ka * s.light_model.ambient.as_dvec3();
        }
        for l in &s.lights {
            let pos = match l.space {
                LightSpace::World => l.position.as_dvec4(),
                LightSpace::Eye => view.inverse() * l.position.as_dvec4(),
            };
            let (dir, att) = if pos.w == 0.0 {
                (pos.truncate().normalize(), 1.0)
            } else {
                let v = pos.truncate() / pos.w - p;
                let d = v.length();
                let a = &l.attenuation;
                let att =
                    1.0 / (a.constant as f64 + a.linear as f64 * d + a.quadratic as f64 * d * d);
                (v / d, att)
            };
            let mut spot = 1.0;
            if pos.w != 0.0 && l.spot.cutoff_deg != 180.0 {
                let sd = l.spot.direction.as_dvec3().normalize();
                let cs = (-dir).dot(sd);
                spot = if cs < (l.spot.cutoff_deg as f64).to_radians().cos() {
                    0.0
                } else {
                    cs.max(0.0).powf(l.spot.exponent as f64)
                };
            }
            c += att * spot * kd * l.diffuse.as_dvec3() * n.dot(dir).max(0.0);
            if ambient {
                c += att * spot * ka * l.ambient.as_dvec3();
            }
        }
        c
    };
    let k = 12;
    let mut out = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let mut acc = DVec3::ZERO;
            for j in 0..k {
                for i in 0..k {
                    let nx = 2.0 * (x as f64 + (i as f64 + 0.5) / k as f64) / w as f64 - 1.0;
                    let ny = 1.0 - 2.0 * (y as f64 + (j as f64 + 0.5) / k as f64) / h as f64;
                    let a = inv * DVec4::new(nx, ny, -1.0, 1.0);
                    let b = inv * DVec4::new(nx, ny, 0.0, 1.0);
                    let (a, b) = (a.truncate() / a.w, b.truncate() / b.w);
                    let d = b - a;
                    acc += shade(a + (-a.y / d.y) * d);
                }
            }
            out.push(acc / (k * k) as f64);
        }
    }
    out
}

fn compare(keep_ambient: bool) {
    let s = scene();
    let mut opts = TraceOptions::from_scene(&s);
    opts.spp = 64;
    opts.max_depth = 2;
    opts.keep_ambient = keep_ambient;
    let out = render(&s, &opts).expect("render");
    let expected = local_reference(&s, keep_ambient);
    let mut close = 0;
    let mut mean = (DVec3::ZERO, DVec3::ZERO);
    for (p, e) in out.rendered.color.pixels.iter().zip(&expected) {
        let p = p.truncate().as_dvec3();
        mean.0 += p;
        mean.1 += *e;
        // 0.5 %, except where a pixel straddles the spot's cone edge (a jump the 64 stratified
        // samples and the 144-point grid resolve differently).
        close += ((p - *e).abs().max_element() <= 0.005 * e.max_element()) as usize;
    }
    let n = expected.len();
    assert!(
        close as f64 >= 0.97 * n as f64,
        "{close} of {n} pixels within 0.5 %"
    );
    let (a, b) = (mean.0 / n as f64, mean.1 / n as f64);
    assert!(
        ((a - b).abs() / b).max_element() < 0.002,
        "means {a} vs {b}"
    );
}

#[test]
fn direct_lighting_equals_the_local_model_without_ambient() {
    compare(false);
}

#[test]
fn keeping_ambient_adds_the_local_models_ambient_terms() {
    compare(true);
}
