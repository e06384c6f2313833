//! Extreme but valid lights in the local renderer (on lavapipe in CI): a directional light of
//! length 1e-30, point lights at 1e30 or with w = 1e-30 (also beyond f32 after the division)
//! light the scene as the f64 equation of `illum::shading` says, not with ambient only.

mod common;

use glam::{DVec3, Mat4, Vec3, Vec4};
use illum::raster::RasterOptions;
use illum::scene::{Attenuation, Camera, Light, Material, Mesh, Shading};
use illum::shading::{LightingEnv, shade_eye};

fn floor() -> Mesh {
    let s = 10.0;
    Mesh {
        positions: vec![
            Vec3::new(-s, 0.0, -s),
            Vec3::new(-s, 0.0, s),
            Vec3::new(s, 0.0, s),
            Vec3::new(s, 0.0, -s),
        ],
        normals: vec![Vec3::Y; 4],
        uvs: None,
        colors: None,
        indices: vec![[0, 1, 2], [0, 2, 3]],
    }
}

#[test]
fn extreme_lights_light_the_scene_as_the_f64_equation_says() {
    let opts = RasterOptions {
        clamp: false,
        ..common::options()
    };
    let Some(mut renderer) = common::renderer(&opts) else {
        return;
    };
    let none = Attenuation::default();
    let linear = Attenuation {
        constant: 1.0,
        linear: 1e-30,
        quadratic: 0.0,
    };
    let cases = [
        (
            "directional 1e-30",
            Vec4::new(1e-30, 1e-30, 1e-30, 0.0),
            none,
        ),
        ("point at 1e30", Vec4::new(1e30, 1e30, 1e30, 1.0), none),
        (
            "point with w = 1e-30",
            Vec4::new(1.0, 1.0, 1.0, 1e-30),
            none,
        ),
        ("point beyond f32", Vec4::new(1e10, 1e10, 1e10, 1e-30), none),
        (
            "linear attenuation at 1e30",
            Vec4::new(1e30, 1e30, 1e30, 1.0),
            linear,
        ),
    ];
    for shading in [Shading::Gouraud, Shading::Phong] {
        for (name, position, attenuation) in cases {
            let mut scene = common::lit_sphere(16, shading);
            scene.camera = Camera::LookAt {
                eye: Vec3::new(0.0, 5.0, 0.0),
                target: Vec3::ZERO,
                up: -Vec3::Z,
                fovy_deg: 20.0,
                near: 0.1,
                far: 20.0,
            };
            scene.light_model.ambient = Vec3::ZERO;
            scene.lights = vec![Light {
                position,
                attenuation,
                specular: Vec3::ZERO,
                ..Light::gl_light0()
            }];
            let material = Material {
                ambient: Vec3::ZERO,
                diffuse: Vec3::new(0.6, 0.5, 0.4),
                specular: Vec3::ZERO,
                ..Material::default()
            };
            scene.objects = vec![common::object(floor(), material, Mat4::IDENTITY)];
            let gpu = renderer.upload(&scene).expect("upload");
            let img = renderer.render(&gpu).expect("render").rendered.color;
            let env = LightingEnv::from_scene(&scene);
            let view = scene.camera.view().as_dmat4();
            let p = view.transform_point3(DVec3::ZERO);
            let n = view.transform_vector3(DVec3::Y);
            let want = shade_eye(&env, &scene.objects[0].material, p, n, true);
            assert!(want.x > 0.1, "{name}: the reference is lit ({want})");
            let got = img.get(8, 8).truncate().as_dvec3();
            assert!(
                ((got - want).abs() / want).max_element() < 1e-4,
                "{name}, {shading:?}: rendered {got}, f64 equation {want}"
            );
        }
    }
}
