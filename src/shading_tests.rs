//! Hand-computed checks of the f64 lighting equation.

use glam::{DVec3, DVec4, Vec3, Vec4};

use super::*;
use crate::scene::{Attenuation, Camera, Spot};

// Materials and lights are f32 in the scene model, so inputs like 0.2 carry ~1e-8 error.
const EPS: f64 = 1e-7;

fn env(lights: Vec<EyeLight>, global: f64) -> LightingEnv {
    LightingEnv {
        lights,
        global_ambient: DVec3::splat(global),
        local_viewer: false,
        two_sided: false,
        specular_model: SpecularModel::Blinn,
        lighting: true,
        normalize: true,
        color_material: None,
    }
}

fn white(position: DVec4) -> EyeLight {
    EyeLight {
        ambient: DVec3::ZERO,
        diffuse: DVec3::ONE,
        specular: DVec3::ONE,
        position,
        spot_direction: DVec3::NEG_Z,
        spot_cutoff_deg: 180.0,
        spot_exponent: 0.0,
        spot_inner_deg: None,
        attenuation: DVec3::new(1.0, 0.0, 0.0),
    }
}

fn material(ambient: f32, diffuse: f32, specular: f32, shininess: f32) -> FacedMaterial {
    FacedMaterial::both(Material {
        ambient: Vec3::splat(ambient),
        diffuse: Vec3::splat(diffuse),
        specular: Vec3::splat(specular),
        shininess,
        ..Material::default()
    })
}

fn close(a: DVec3, b: f64) {
    assert!(
        (a - DVec3::splat(b)).abs().max_element() < EPS,
        "{a} vs {b}"
    );
}

#[test]
fn default_material_head_on() {
    // 0.2·0.2 global ambient + 1·0.8 diffuse.
    let e = env(vec![white(DVec4::new(0.0, 0.0, 1.0, 0.0))], 0.2);
    let c = shade_eye(&e, &FacedMaterial::default(), DVec3::ZERO, DVec3::Z, true);
    close(c, 0.84);
}

#[test]
fn attenuation_scales_ambient_and_diffuse() {
    // d = 2, att = 1/(1 + 0.5·2 + 0.25·4) = 1/3; light ambient 0.5 · a_m 0.2 = 0.1.
    let mut l = white(DVec4::new(0.0, 0.0, 2.0, 1.0));
    l.ambient = DVec3::splat(0.5);
    l.attenuation = DVec3::new(1.0, 0.5, 0.25);
    let c = shade_eye(
        &env(vec![l], 0.0),
        &material(0.2, 0.8, 0.0, 0.0),
        DVec3::ZERO,
        DVec3::Z,
        true,
    );
    close(c, (0.1 + 0.8) / 3.0);
}

#[test]
fn blinn_and_phong_specular_at_45_degrees() {
    // L at 45° from n: n·h = cos 22.5°, so (n·h)² = (1 + cos 45°)/2; r·v = cos 45°, squared 0.5.
    let l = white(DVec4::new(1.0, 0.0, 1.0, 0.0).normalize());
    let mut e = env(vec![l], 0.0);
    let m = material(0.0, 0.0, 1.0, 2.0);
    close(
        shade_eye(&e, &m, DVec3::ZERO, DVec3::Z, true),
        (1.0 + 0.5f64.sqrt()) / 2.0,
    );
    e.specular_model = SpecularModel::Phong;
    close(shade_eye(&e, &m, DVec3::ZERO, DVec3::Z, true), 0.5);
}

#[test]
fn no_specular_without_direct_light_even_for_shininess_zero() {
    let m = material(0.0, 0.0, 1.0, 0.0);
    for dir in [DVec3::NEG_Z, DVec3::X] {
        let e = env(vec![white(dir.extend(0.0))], 0.0);
        close(shade_eye(&e, &m, DVec3::ZERO, DVec3::Z, true), 0.0);
    }
    // Lit: 0^0 convention gives the full specular colour.
    let e = env(vec![white(DVec4::new(1.0, 0.0, 1.0, 0.0).normalize())], 0.0);
    close(shade_eye(&e, &m, DVec3::ZERO, DVec3::Z, true), 1.0);
}

#[test]
fn spot_cone_and_exponent() {
    let mut l = white(DVec4::new(0.0, 0.0, 1.0, 1.0));
    l.spot_cutoff_deg = 30.0;
    l.spot_exponent = 2.0;
    let e = env(vec![l], 0.0);
    // Only the diffuse term, with n = L so max(n·L, 0) = 1 and the spot factor shows alone.
    let m = material(0.0, 1.0, 0.0, 0.0);
    let at = |angle_deg: f64| {
        let p = DVec3::new(angle_deg.to_radians().tan(), 0.0, 0.0);
        let n = DVec3::new(0.0, 0.0, 1.0) - p;
        shade_eye(&e, &m, p, n, true)
    };
    close(at(0.0), 1.0);
    close(at(20.0), 20f64.to_radians().cos().powi(2));
    close(at(40.0), 0.0);
}

#[test]
fn gltf_smooth_spot_falloff() {
    let mut l = white(DVec4::new(0.0, 0.0, 1.0, 1.0));
    l.spot_cutoff_deg = 40.0;
    l.spot_inner_deg = Some(20.0);
    let e = env(vec![l], 0.0);
    let m = material(0.0, 1.0, 0.0, 0.0);
    let at = |angle_deg: f64| {
        let p = DVec3::new(angle_deg.to_radians().tan(), 0.0, 0.0);
        let n = DVec3::new(0.0, 0.0, 1.0) - p;
        shade_eye(&e, &m, p, n, true)
    };
    // Full inside the inner cone, 0 beyond the outer one.
    close(at(0.0), 1.0);
    close(at(19.0), 1.0);
    close(at(41.0), 0.0);
    // At 30° by hand: t = (cos 30° − cos 40°)/(cos 20° − cos 40°)
    // = (0.8660254 − 0.7660444)/(0.9396926 − 0.7660444) = 0.5757674, t² = 0.3315081.
    close(at(30.0), 0.3315081);
}

#[test]
fn a_directional_light_has_a_cone_too() {
    // OpenGL 2.1 §2.14.1: the spot factor uses VP_pli whatever w. Light from +z, axis tilted
    // 20° away from -z: cos 20° = 0.9396926 passes a 30° cutoff, and exponent 2 gives cos² 20°.
    let mut l = white(DVec4::new(0.0, 0.0, 1.0, 0.0));
    l.spot_direction = DVec3::new(20f64.to_radians().sin(), 0.0, -20f64.to_radians().cos());
    l.spot_cutoff_deg = 30.0;
    l.spot_exponent = 2.0;
    let m = material(0.0, 1.0, 0.0, 0.0);
    let shade =
        |l: &EyeLight| shade_eye(&env(vec![l.clone()], 0.0), &m, DVec3::ZERO, DVec3::Z, true);
    close(shade(&l), 0.8830222);
    // A 10° cutoff leaves it outside the cone: black.
    l.spot_cutoff_deg = 10.0;
    close(shade(&l), 0.0);
}

#[test]
fn two_sided_uses_back_material_and_flipped_normal() {
    let e1 = env(vec![white(DVec4::new(0.0, 0.0, 1.0, 0.0))], 0.0);
    let mut m = material(0.0, 0.5, 0.0, 0.0);
    m.back.diffuse = Vec3::new(0.1, 0.2, 0.3);
    // One-sided: the back face keeps the front material and its normal, which faces away.
    close(shade_eye(&e1, &m, DVec3::ZERO, DVec3::NEG_Z, false), 0.0);
    let mut e2 = e1.clone();
    e2.two_sided = true;
    let c = shade_eye(&e2, &m, DVec3::ZERO, DVec3::NEG_Z, false);
    assert!(
        (c - DVec3::new(0.1, 0.2, 0.3)).abs().max_element() < 1e-7,
        "{c}"
    );
    // Front faces are unchanged by two-sided lighting.
    close(shade_eye(&e2, &m, DVec3::ZERO, DVec3::Z, true), 0.5);
}

#[test]
fn local_viewer_changes_the_half_vector() {
    // Surface point at (1,0,0) seen from the origin: V = (-1,0,0); L = n = +z.
    let mut e = env(vec![white(DVec4::new(0.0, 0.0, 1.0, 0.0))], 0.0);
    let m = material(0.0, 0.0, 1.0, 2.0);
    let p = DVec3::X;
    close(shade_eye(&e, &m, p, DVec3::Z, true), 1.0);
    e.local_viewer = true;
    close(shade_eye(&e, &m, p, DVec3::Z, true), 0.5);
}

#[test]
fn emission_and_unlit() {
    let mut m = material(0.0, 0.25, 0.0, 0.0);
    m.front.emission = Vec3::splat(0.5);
    let mut e = env(vec![], 0.0);
    close(shade_eye(&e, &m, DVec3::ZERO, DVec3::Z, true), 0.5);
    e.lighting = false;
    close(shade_eye(&e, &m, DVec3::ZERO, DVec3::Z, true), 0.25);
}

#[test]
fn light_on_the_surface_and_zero_normal_stay_finite() {
    let mut l = white(DVec4::new(0.0, 0.0, 0.0, 1.0));
    l.ambient = DVec3::splat(1.0);
    l.attenuation = DVec3::new(0.0, 1.0, 0.0);
    let e = env(vec![l], 0.0);
    let m = material(0.5, 0.5, 0.5, 10.0);
    let c = shade_eye(&e, &m, DVec3::ZERO, DVec3::Z, true);
    assert!(c.is_finite());
    close(c, 0.5 / MIN_ATTENUATION_DENOMINATOR);
    let c = shade_eye(&e, &m, DVec3::new(0.0, 0.0, -1.0), DVec3::ZERO, true);
    // L = +z, d = 1, att = 1: only the ambient term, since a zero normal sees no light.
    close(c, 0.5);
}

#[test]
fn world_lights_move_into_eye_space_and_eye_lights_stay() {
    let scene = Scene {
        animation: None,
        camera: Camera::LookAt {
            eye: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fovy_deg: 45.0,
            near: 0.1,
            far: 100.0,
        },
        lights: vec![
            Light {
                position: Vec4::new(1.0, 2.0, 3.0, 1.0),
                spot: Spot {
                    direction: Vec3::new(0.0, 0.0, -2.0),
                    ..Spot::default()
                },
                attenuation: Attenuation::default(),
                ..Light::gl_light0()
            },
            Light {
                position: Vec4::new(1.0, 2.0, 3.0, 1.0),
                space: LightSpace::Eye,
                ..Light::gl_light0()
            },
            Light {
                enabled: false,
                ..Light::gl_light0()
            },
        ],
        ..Scene::default()
    };
    let e = LightingEnv::from_scene(&scene);
    assert_eq!(e.lights.len(), 2, "disabled lights are dropped");
    assert_eq!(e.lights[0].position, DVec4::new(1.0, 2.0, -2.0, 1.0));
    assert_eq!(e.lights[0].spot_direction, DVec3::NEG_Z);
    assert_eq!(e.lights[1].position, DVec4::new(1.0, 2.0, 3.0, 1.0));
}

#[test]
fn clamp_is_per_channel() {
    assert_eq!(
        clamp_color(DVec3::new(-1.0, 0.5, 2.0)),
        DVec3::new(0.0, 0.5, 1.0)
    );
}

/// Colour material by hand: DIFFUSE on the front only, a white light straight on (n·L = 1),
/// global ambient 0.2 times the untouched ambient 0.2; the back face (two-sided) keeps its
/// material; lighting off shows the colour itself.
#[test]
fn colour_material_replaces_the_chosen_term_per_vertex() {
    use crate::scene::{ColorMaterial, ColorMaterialFace, ColorMaterialMode};
    let mut e = env(vec![white(DVec4::new(0.0, 0.0, 1.0, 0.0))], 0.2);
    e.two_sided = true;
    e.color_material = Some(ColorMaterial {
        face: ColorMaterialFace::Front,
        mode: ColorMaterialMode::Diffuse,
    });
    let m = FacedMaterial::default();
    let c = Vec4::new(0.5, 0.25, 1.0, 1.0);
    let front = shade_vertex(&e, &m, Some(c), DVec3::ZERO, DVec3::Z, true);
    let want = DVec3::new(0.5, 0.25, 1.0) + DVec3::splat(0.2 * 0.2);
    assert!((front - want).abs().max_element() < EPS, "{front}");
    // The back face (its normal -z flipped towards the light) lights its own diffuse 0.8.
    let back = shade_vertex(&e, &m, Some(c), DVec3::ZERO, -DVec3::Z, false);
    assert!(
        (back - DVec3::splat(0.2 * 0.2 + 0.8)).abs().max_element() < EPS,
        "{back}"
    );
    assert_eq!(
        shade_vertex(&e, &m, None, DVec3::ZERO, DVec3::Z, true),
        shade_eye(&e, &m, DVec3::ZERO, DVec3::Z, true)
    );
    e.lighting = false;
    let unlit = shade_vertex(&e, &m, Some(c), DVec3::ZERO, DVec3::Z, true);
    assert!((unlit - c.truncate().as_dvec3()).abs().max_element() < EPS);
}
