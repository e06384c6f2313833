//! Numerical stress: extreme shininess, grazing light and view, huge and tiny normals and
//! scene scales, a light on the surface, degenerate spot cones and huge attenuation. No NaN or
//! Inf may reach an image, and where the equation is well defined per-pixel shading agrees with
//! the f64 reference.
//!
//! Tolerance: 1e-4 relative, plus the f32 condition of the powers: `x^s` turns a relative
//! rounding error δ of `x` into `s·δ`, so the bound grows by 3e-7·max(shininess, exponent).

mod common;

use std::cell::RefCell;
use std::sync::Arc;

use common::aov::{aov_options, compare};
use glam::{Mat4, Vec3};
use illum::raster::{RasterOptions, Renderer};
use illum::scene::{Attenuation, Light, Scene, Shading, Spot};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

const SHININESS: [f32; 6] = [0.0, 1e-3, 128.0, 270.0, 1e4, 1e6];
const SCALES: [f32; 3] = [1e-4, 1.0, 1e5];
const CUTOFFS: [f32; 4] = [0.0, 90.0, 180.0, 35.0];
const EXPONENTS: [f32; 3] = [0.0, 1e3, 2.0];
const ATTENUATIONS: [(f32, f32, f32); 4] = [
    (1.0, 0.0, 0.0),
    (1e30, 0.0, 0.0),
    (0.0, 0.0, 1e30),
    (0.5, 0.25, 0.125),
];

#[derive(Debug, Clone)]
struct Case {
    shininess: f32,
    scale: f32,
    cutoff: f32,
    exponent: f32,
    attenuation: (f32, f32, f32),
    /// Light direction: azimuth and elevation in degrees (elevation 0 grazes the equator).
    light_az: f32,
    light_el: f32,
    /// Eye elevation in degrees (near 90 looks straight down, near 0 grazes).
    eye_el: f32,
    normal_length: f32,
    directional: bool,
}

fn case() -> impl Strategy<Value = Case> {
    (
        (
            0..SHININESS.len(),
            0..SCALES.len(),
            0..CUTOFFS.len(),
            0..EXPONENTS.len(),
        ),
        (
            0..ATTENUATIONS.len(),
            -180f32..180.0,
            -5f32..89.0,
            0f32..89.0,
        ),
        (
            prop_oneof![Just(1e-30f32), Just(1.0), Just(1e30)],
            any::<bool>(),
        ),
    )
        .prop_map(
            |((s, sc, c, e), (a, az, el, eye), (nl, directional))| Case {
                shininess: SHININESS[s],
                scale: SCALES[sc],
                cutoff: CUTOFFS[c],
                exponent: EXPONENTS[e],
                attenuation: ATTENUATIONS[a],
                light_az: az,
                light_el: el,
                eye_el: eye,
                normal_length: nl,
                directional,
            },
        )
}

fn dir(az_deg: f32, el_deg: f32) -> Vec3 {
    let (az, el) = (az_deg.to_radians(), el_deg.to_radians());
    Vec3::new(el.cos() * az.sin(), el.sin(), el.cos() * az.cos())
}

fn scene(c: &Case) -> Scene {
    let mut scene = common::lit_sphere(48, Shading::Phong);
    let s = c.scale;
    let eye = dir(0.0, c.eye_el) * 5.0 * s;
    scene.camera = illum::scene::Camera::LookAt {
        eye,
        target: Vec3::ZERO,
        up: if c.eye_el > 80.0 { Vec3::Z } else { Vec3::Y },
        fovy_deg: 30.0,
        near: 1.0 * s,
        far: 20.0 * s,
    };
    let mut mesh = common::uv_sphere(16, 32, 1.0);
    for n in &mut mesh.normals {
        *n *= c.normal_length;
    }
    scene.objects[0].mesh = Arc::new(mesh);
    scene.objects[0].transform = Mat4::from_scale(Vec3::splat(s));
    scene.objects[0].material.front.shininess = c.shininess;
    let l = dir(c.light_az, c.light_el);
    let (k0, k1, k2) = c.attenuation;
    scene.lights = vec![Light {
        position: if c.directional {
            l.extend(0.0)
        } else {
            (l * 3.0 * s).extend(1.0)
        },
        ambient: Vec3::splat(0.1),
        attenuation: Attenuation {
            constant: k0,
            linear: k1 / s,
            quadratic: k2 / (s * s),
        },
        spot: Spot {
            direction: -l,
            cutoff_deg: c.cutoff,
            exponent: c.exponent,
            ..Spot::default()
        },
        ..Light::gl_light0()
    }];
    scene
}

fn run_cases(cases: u32, check: impl Fn(&mut Renderer, &Case) -> Result<(), TestCaseError>) {
    let Some(r) = common::renderer(&aov_options()) else {
        return;
    };
    // proptest wants a `Fn`; the renderer is reused across cases.
    let r = RefCell::new(r);
    let mut runner = TestRunner::new(Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    });
    runner
        .run(&case(), |c| check(&mut r.borrow_mut(), &c))
        .unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn per_pixel_shading_agrees_and_stays_finite() {
    run_cases(24, |r, c| {
        let a = compare(r, &scene(c), 1e-2);
        eprintln!(
            "{c:?}: covered {} skipped {} worst {:e}",
            a.covered, a.skipped, a.worst_relative
        );
        prop_assert!(a.covered > 200, "{:?}: {:?}", c, a);
        prop_assert_eq!(a.non_finite, 0, "{:?}", c);
        let tolerance = 1e-4 + 3e-7 * c.shininess.max(c.exponent) as f64;
        prop_assert!(a.worst_relative <= tolerance, "{:?}: {:?}", c, a);
        Ok(())
    });
}

#[test]
fn clamped_gouraud_and_flat_stay_finite_and_in_range() {
    let Some(r) = common::renderer(&common::options()) else {
        return;
    };
    let r = RefCell::new(r);
    let mut runner = TestRunner::new(Config {
        cases: 12,
        failure_persistence: None,
        ..Config::default()
    });
    runner
        .run(
            &(
                case(),
                prop_oneof![Just(Shading::Gouraud), Just(Shading::Flat)],
            ),
            |(c, shading)| {
                let mut s = scene(&c);
                s.settings.shading = shading;
                let mut r = r.borrow_mut();
                let gpu = r.upload(&s).expect("upload");
                let img = r.render(&gpu).expect("render").rendered.color;
                prop_assert!(
                    img.pixels
                        .iter()
                        .all(|p| p.is_finite() && p.min_element() >= 0.0 && p.max_element() <= 1.0)
                );
                Ok(())
            },
        )
        .unwrap_or_else(|e| panic!("{e}"));
}

/// The case the property test above once found: at scene scale 1e-4, lavapipe's interpolation
/// of clamped Gouraud colours overshot 1 by 1e-3 in a float target, until the fragment stage
/// clamped again.
#[test]
fn tiny_scene_gouraud_stays_in_range_in_a_float_target() {
    let Some(mut r) = common::renderer(&common::options()) else {
        return;
    };
    let c = Case {
        shininess: 0.0,
        scale: 1e-4,
        cutoff: 0.0,
        exponent: 0.0,
        attenuation: (1.0, 0.0, 0.0),
        light_az: 0.0,
        light_el: 72.9804,
        eye_el: 49.75521,
        normal_length: 1e-30,
        directional: true,
    };
    let mut s = scene(&c);
    s.settings.shading = Shading::Gouraud;
    let gpu = r.upload(&s).expect("upload");
    let img = r.render(&gpu).expect("render").rendered.color;
    let worst = img
        .pixels
        .iter()
        .map(|p| p.max_element())
        .fold(0.0f32, f32::max);
    assert!(worst <= 1.0, "brightest channel {worst}");
    assert!(worst > 0.5, "the sphere should be lit: {worst}");
}

/// A point light exactly on a vertex (d = 0 there), with no constant attenuation: the vertex
/// gets `L = 0` and the floored attenuation, and nothing becomes NaN or Inf, clamped or HDR.
#[test]
fn light_on_the_surface() {
    for clamp in [true, false] {
        let opts = RasterOptions {
            clamp,
            ..common::options()
        };
        let Some(mut r) = common::renderer(&opts) else {
            return;
        };
        let mut s = common::lit_sphere(48, Shading::Gouraud);
        let vertex = s.objects[0].mesh.positions[40];
        s.lights[0].position = vertex.extend(1.0);
        s.lights[0].ambient = Vec3::splat(0.5);
        s.lights[0].attenuation = Attenuation {
            constant: 0.0,
            linear: 1.0,
            quadratic: 0.0,
        };
        for shading in [Shading::Gouraud, Shading::Phong, Shading::Flat] {
            s.settings.shading = shading;
            let gpu = r.upload(&s).expect("upload");
            let img = r.render(&gpu).expect("render").rendered.color;
            assert!(common::all_finite(&img), "{shading:?} clamp {clamp}");
        }
    }
}
