//! The shadow mask against analytic geometry: a square blocker between a point light and a
//! floor casts a square shadow whose corners are the blocker's projected from the light.

use std::sync::Arc;

use glam::{DVec3, Mat4, Vec3, Vec4};

use super::shadow_mask;
use crate::scene::{Camera, FacedMaterial, Light, Object, Scene, primitives};

const LIGHT: DVec3 = DVec3::new(0.3, 2.0, 0.2);
/// The blocker: a square of half-size `B` at height `H`, centred on the y axis.
const B: f64 = 0.25;
const H: f64 = 0.8;

fn scene(w: u32) -> Scene {
    let plane = |size: f32, y: f32| Object {
        name: format!("plane{y}"),
        mesh: Arc::new(primitives::plane(1, 1, size)),
        material: FacedMaterial::default(),
        transform: Mat4::from_translation(Vec3::new(0.0, y, 0.0)),
        shading: None,
    };
    let mut s = Scene {
        animation: None,
        name: "shadow".into(),
        camera: Camera::LookAt {
            eye: Vec3::new(-0.4, 3.0, 1.5),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fovy_deg: 50.0,
            near: 0.1,
            far: 10.0,
        },
        lights: vec![Light {
            position: LIGHT.as_vec3().extend(1.0),
            ..Light::gl_light0()
        }],
        objects: vec![plane(4.0, 0.0), plane(2.0 * B as f32, H as f32)],
        ..Scene::default()
    };
    s.settings.width = w;
    s.settings.height = w;
    s
}

/// Distance from `q` (on a plane y = const) to the edge of the square `|x|, |z| <= half`
/// centred at `c`: positive inside.
fn inside(q: DVec3, c: DVec3, half: f64) -> f64 {
    half - (q.x - c.x).abs().max((q.z - c.z).abs())
}

#[test]
fn mask_is_one_exactly_in_the_analytic_shadow() {
    let s = scene(96);
    let mask = shadow_mask(&s);
    let inv = (s.camera.projection(1.0).as_dmat4() * s.camera.view().as_dmat4()).inverse();
    let eye = s.camera.eye().as_dvec3();
    // The shadow on the floor: the blocker projected from the light, scale k about the light.
    let k = LIGHT.y / (LIGHT.y - H);
    let shadow_centre = LIGHT + (DVec3::new(0.0, H, 0.0) - LIGHT) * k;
    let (mut checked, mut shadowed, mut skipped, mut surface) = (0, 0, 0, 0);
    for y in 0..96 {
        for x in 0..96 {
            let ndc = glam::DVec4::new(
                2.0 * (x as f64 + 0.5) / 96.0 - 1.0,
                1.0 - 2.0 * (y as f64 + 0.5) / 96.0,
                0.0,
                1.0,
            );
            let p = inv * ndc;
            let d = (p.truncate() / p.w - eye).normalize();
            let at = |h: f64| eye + d * ((h - eye.y) / d.y);
            let top = at(H);
            let floor = at(0.0);
            let seen = inside(top, DVec3::ZERO, B) >= 0.0 || inside(floor, DVec3::ZERO, 2.0) > 0.0;
            let (expected, margin) = if inside(top, DVec3::ZERO, B) >= 0.0 {
                (false, inside(top, DVec3::ZERO, B))
            } else if inside(floor, DVec3::ZERO, 2.0) > 0.0 {
                let m = inside(floor, shadow_centre, B * k);
                (m > 0.0, m.abs().min(inside(top, DVec3::ZERO, B).abs()))
            } else {
                (false, inside(floor, DVec3::ZERO, 2.0).abs())
            };
            // Pixels whose centre lies within a hair of an edge could go either way.
            if margin < 1e-3 {
                skipped += 1;
                continue;
            }
            checked += 1;
            surface += seen as usize;
            shadowed += expected as usize;
            let got = mask.image.get(x, y);
            assert_eq!(
                got,
                if expected {
                    Vec4::ONE
                } else {
                    Vec4::new(0.0, 0.0, 0.0, 1.0)
                },
                "pixel ({x}, {y})"
            );
        }
    }
    assert!(
        checked > 9000 && shadowed > 300 && surface > 8000,
        "{checked} {shadowed}"
    );
    assert!(
        (shadowed..=shadowed + skipped).contains(&mask.shadowed_pixels),
        "{} shadowed, expected {shadowed} + up to {skipped} edge pixels",
        mask.shadowed_pixels
    );
    assert!((surface..=surface + skipped).contains(&mask.surface_pixels));
}

#[test]
fn lights_behind_the_surface_or_outside_the_cone_cast_no_mask() {
    let mut s = scene(32);
    // Below the floor: every visible point faces away from it (its own geometry is no shadow).
    s.lights[0].position = Vec4::new(0.0, -1.0, 0.0, 1.0);
    assert_eq!(shadow_mask(&s).shadowed_pixels, 0);
    // A spot above the blocker pointing away from the scene lights nothing, so shadows nothing.
    s.lights[0].position = LIGHT.as_vec3().extend(1.0);
    s.lights[0].spot.cutoff_deg = 10.0;
    s.lights[0].spot.direction = Vec3::Y;
    assert_eq!(shadow_mask(&s).shadowed_pixels, 0);
    s.lights[0].spot.direction = -Vec3::Y;
    assert!(shadow_mask(&s).shadowed_pixels > 0);
    // A light without diffuse or specular colour lights nothing.
    s.lights[0].diffuse = Vec3::ZERO;
    s.lights[0].specular = Vec3::ZERO;
    assert_eq!(shadow_mask(&s).shadowed_pixels, 0);
}
