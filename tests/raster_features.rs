//! Feature tests of the Vulkan renderer: shader-variant selection (feature skips), flat-shading
//! sources, per-vertex clamping, unlit rendering, MSAA, devices and error reporting.

mod common;

use std::sync::Arc;

use glam::{DVec3, Mat4, Vec3, Vec4};
use illum::raster::{self, RasterError, RasterOptions};
use illum::scene::{Attenuation, FlatSource, Light, Mesh, Scene, Shading, Spot};
use illum::shading::{LightingEnv, shade_eye};

fn render(scene: &Scene, opts: &RasterOptions) -> Option<illum::image::Rendered> {
    let mut r = common::renderer(opts)?;
    let gpu = r.upload(scene).expect("upload");
    Some(r.render(&gpu).expect("render").rendered)
}

#[test]
fn a_scene_needing_little_gets_the_smallest_variant() {
    let Some(mut r) = common::renderer(&common::options()) else {
        return;
    };
    // One unattenuated point light, no spot, no specular material.
    let mut scene = common::lit_sphere(64, Shading::Gouraud);
    scene.objects[0].material.front.specular = Vec3::ZERO;
    let small = r.upload(&scene).unwrap();
    assert_eq!(small.variant_names(), ["gouraud"]);
    let small_img = r.render(&small).unwrap().rendered.color;

    let mut full = common::options();
    full.all_features = true;
    let Some(mut rf) = common::renderer(&full) else {
        return;
    };
    let big = rf.upload(&scene).unwrap();
    assert_eq!(big.variant_names(), ["gouraud+spot+attenuation+specular"]);
    let big_img = rf.render(&big).unwrap().rendered.color;
    // The skipped code computes factors of 1 and +0 here: the images are the same.
    let diff = small_img
        .pixels
        .iter()
        .zip(&big_img.pixels)
        .map(|(a, b)| (*a - *b).abs().max_element())
        .fold(0.0f32, f32::max);
    assert!(diff < 1e-6, "{diff}");

    // Each feature switches its code on.
    scene.objects[0].material.front.specular = Vec3::ONE;
    scene.lights[0].attenuation = Attenuation {
        constant: 1.0,
        linear: 0.1,
        quadratic: 0.0,
    };
    scene.lights.push(Light {
        position: Vec4::new(0.0, 2.0, 2.0, 1.0),
        spot: Spot {
            direction: Vec3::new(0.0, -1.0, -1.0),
            cutoff_deg: 20.0,
            exponent: 1.0,
            ..Spot::default()
        },
        ..Light::gl_light0()
    });
    scene.light_model.two_sided = true;
    scene.light_model.local_viewer = true;
    scene.settings.shading = Shading::Phong;
    let gpu = r.upload(&scene).unwrap();
    assert_eq!(
        gpu.variant_names(),
        ["phong_shading+spot+attenuation+specular+local_viewer+two_sided+uniform_lights"]
    );
    // Specular is skipped per object: a matte second object gets no specular code.
    let mut matte = scene.objects[0].clone();
    matte.material.front.specular = Vec3::ZERO;
    matte.material.back.specular = Vec3::ZERO;
    scene.objects.push(matte);
    assert_eq!(
        r.upload(&scene).unwrap().variant_names(),
        [
            "phong_shading+spot+attenuation+specular+local_viewer+two_sided+uniform_lights",
            "phong_shading+spot+attenuation+two_sided+uniform_lights"
        ]
    );
    scene.light_model.lighting = false;
    assert_eq!(
        r.upload(&scene).unwrap().variant_names(),
        ["unlit", "unlit"]
    );
}

#[test]
fn pipelines_are_cached_per_variant() {
    let Some(mut r) = common::renderer(&common::options()) else {
        return;
    };
    let mut scene = common::lit_sphere(32, Shading::Gouraud);
    let mut second = scene.objects[0].clone();
    second.shading = Some(Shading::Phong);
    second.transform = Mat4::from_translation(Vec3::new(1.0, 0.0, -1.0));
    scene.objects.push(second.clone());
    scene.objects.push(second);
    let gpu = r.upload(&scene).unwrap();
    r.render(&gpu).unwrap();
    assert_eq!(r.pipeline_count(), 2);
    r.render(&gpu).unwrap();
    let again = r.upload(&scene).unwrap();
    r.render(&again).unwrap();
    assert_eq!(r.pipeline_count(), 2);
}

/// One triangle facing the camera with three different vertex normals.
fn triangle_scene(flat_source: FlatSource) -> Scene {
    let mut scene = common::lit_sphere(64, Shading::Flat);
    scene.settings.flat_source = flat_source;
    let mesh = Mesh {
        positions: vec![
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.2),
            Vec3::new(0.0, 1.0, -0.3),
        ],
        normals: vec![
            Vec3::new(-0.5, 0.0, 1.0),
            Vec3::new(0.6, -0.3, 1.0),
            Vec3::new(0.0, 0.8, 0.6),
        ],
        uvs: None,
        colors: None,
        indices: vec![[0, 1, 2]],
    };
    scene.objects[0].mesh = Arc::new(mesh);
    scene
}

#[test]
fn flat_shading_sources_match_the_f64_equation() {
    let opts = RasterOptions {
        clamp: false,
        ..common::options()
    };
    for source in [
        FlatSource::LastVertex,
        FlatSource::FirstVertex,
        FlatSource::FaceNormal,
    ] {
        let scene = triangle_scene(source);
        let Some(img) = render(&scene, &opts) else {
            return;
        };
        let view = scene.camera.view().as_dmat4();
        let mesh = &scene.objects[0].mesh;
        let eye = |p: Vec3| view.transform_point3(p.as_dvec3());
        let eye_n = |n: DVec3| view.transform_vector3(n);
        let (p, n) = match source {
            FlatSource::LastVertex => (eye(mesh.positions[2]), eye_n(mesh.normals[2].as_dvec3())),
            FlatSource::FirstVertex => (eye(mesh.positions[0]), eye_n(mesh.normals[0].as_dvec3())),
            FlatSource::FaceNormal => {
                let [a, b, c] = mesh.triangle(0).map(|v| v.as_dvec3());
                (
                    view.transform_point3((a + b + c) / 3.0),
                    eye_n((b - a).cross(c - a)),
                )
            }
        };
        let env = LightingEnv::from_scene(&scene);
        let expected = shade_eye(&env, &scene.objects[0].material, p, n, true);
        let centre = img.color.get(32, 32).truncate().as_dvec3();
        assert!(
            ((centre - expected).abs() / expected).max_element() < 1e-5,
            "{source:?}: {centre} vs {expected}"
        );
        // One colour over the whole triangle.
        let bg = scene.settings.background;
        let covered: Vec<Vec4> = img
            .color
            .pixels
            .iter()
            .copied()
            .filter(|p| *p != bg)
            .collect();
        assert!(covered.len() > 500);
        assert!(
            covered
                .iter()
                .all(|c| (*c - covered[0]).abs().max_element() < 1e-6)
        );
    }
}

/// OpenGL clamps each vertex colour before interpolating: next to an over-bright vertex the
/// clamped image is darker than the HDR image even where the HDR image is below 1.
#[test]
fn gouraud_clamps_per_vertex_before_interpolation() {
    let mut scene = triangle_scene(FlatSource::LastVertex);
    scene.settings.shading = Shading::Gouraud;
    scene.lights[0] = Light {
        position: Vec4::new(-1.0, -1.0, 1.0, 1.0),
        diffuse: Vec3::splat(4.0),
        attenuation: Attenuation {
            constant: 0.0,
            linear: 0.0,
            quadratic: 1.0,
        },
        ..Light::default()
    };
    let hdr = RasterOptions {
        clamp: false,
        ..common::options()
    };
    let (Some(h), Some(c)) = (render(&scene, &hdr), render(&scene, &common::options())) else {
        return;
    };
    let bg = scene.settings.background;
    let mut darker = 0;
    for (hp, cp) in h.color.pixels.iter().zip(&c.color.pixels) {
        if *hp == bg {
            continue;
        }
        assert!(cp.max_element() <= 1.0);
        assert!(cp.x <= hp.x.min(1.0) + 1e-6, "{cp} vs {hp}");
        if hp.x < 0.95 && cp.x < hp.x - 0.05 {
            darker += 1;
        }
    }
    assert!(darker > 50, "only {darker} pixels show per-vertex clamping");
    assert!(
        h.color.pixels.iter().any(|p| p.x > 1.5),
        "the HDR image keeps values above 1"
    );
}

#[test]
fn unlit_shows_the_front_diffuse_colour() {
    let mut scene = common::lit_sphere(48, Shading::Phong);
    scene.light_model.lighting = false;
    let Some(img) = render(&scene, &common::options()) else {
        return;
    };
    let diffuse = scene.objects[0].material.front.diffuse.extend(1.0);
    let bg = scene.settings.background;
    let mut covered = 0;
    for p in &img.color.pixels {
        if *p != bg {
            covered += 1;
            assert!((*p - diffuse).abs().max_element() < 1e-6, "{p}");
        }
    }
    assert!(covered > 500);
}

#[test]
fn msaa_smooths_edges_only() {
    let scene = common::lit_sphere(64, Shading::Gouraud);
    let Some(one) = render(&scene, &common::options()) else {
        return;
    };
    let opts4 = RasterOptions {
        msaa: 4,
        ..common::options()
    };
    let four = match raster::Renderer::new(&opts4) {
        Err(RasterError::Msaa { supported, .. }) => {
            eprintln!("MSAA 4 unsupported here: {supported:?}");
            return;
        }
        other => {
            let mut r = other.expect("renderer");
            let gpu = r.upload(&scene).unwrap();
            r.render(&gpu).unwrap().rendered
        }
    };
    let bg = scene.settings.background;
    let size = scene.settings.width as i32;
    let covered = |x: i32, y: i32| {
        x >= 0 && y >= 0 && x < size && y < size && one.color.get(x as u32, y as u32) != bg
    };
    let (mut edge, mut edge_smoothed, mut interior_worst) = (0, 0, 0.0f32);
    for y in 0..size {
        for x in 0..size {
            let d = (one.color.get(x as u32, y as u32) - four.color.get(x as u32, y as u32))
                .abs()
                .max_element();
            let neighbours = (-1..=1)
                .flat_map(|dy| (-1..=1).map(move |dx| (dx, dy)))
                .filter(|&(dx, dy)| covered(x + dx, y + dy))
                .count();
            if covered(x, y) && neighbours < 9 {
                edge += 1;
                edge_smoothed += (d > 1e-3) as usize;
            } else if neighbours == 9 {
                interior_worst = interior_worst.max(d);
            }
        }
    }
    // The outline is antialiased (where the sphere is darker than the background edge pixels may
    // not change); inside, only pixels on triangle edges blend two nearly equal
    // Gouraud colours.
    assert!(
        edge > 50 && edge_smoothed * 2 >= edge,
        "{edge_smoothed} of {edge}"
    );
    assert!(
        interior_worst < 0.02,
        "interior changed by {interior_worst}"
    );
}

#[test]
fn bad_options_and_scenes_are_clear_errors() {
    let e = raster::Renderer::new(&RasterOptions {
        msaa: 3,
        ..common::options()
    });
    assert!(matches!(e, Err(RasterError::Option(_))));
    let e = raster::Renderer::new(&RasterOptions {
        msaa: 4,
        aovs: true,
        ..common::options()
    });
    assert!(matches!(e, Err(RasterError::Option(_))));
    match raster::Renderer::new(&RasterOptions {
        msaa: 8,
        ..common::options()
    }) {
        Ok(_) => {}
        Err(RasterError::Msaa { supported, .. }) => {
            assert!(
                supported.contains(&1) && !supported.contains(&8),
                "{supported:?}"
            )
        }
        Err(e) if std::env::var_os("CI").is_some() => panic!("{e}"),
        Err(e) => eprintln!("no Vulkan: {e}"),
    }
    let e = raster::Renderer::new(&RasterOptions {
        color_format: raster::ColorFormat::Rgba8,
        clamp: false,
        ..common::options()
    });
    assert!(matches!(e, Err(RasterError::Option(_))), "HDR into 8 bits");
    let Some(mut r) = common::renderer(&common::options()) else {
        return;
    };
    let mut scene = common::lit_sphere(16, Shading::Gouraud);
    let mut mesh = (*scene.objects[0].mesh).clone();
    mesh.indices.push([0, 1, 1_000_000]);
    scene.objects[0].mesh = Arc::new(mesh);
    match r.upload(&scene) {
        Err(RasterError::Scene { field, .. }) => assert!(field.contains("indices"), "{field}"),
        other => panic!("expected a scene error, got {:?}", other.map(|_| ())),
    }
    scene.settings.width = 0;
    assert!(matches!(r.upload(&scene), Err(RasterError::Scene { .. })));
}

#[test]
fn devices_are_listed_and_chosen_by_name_or_index() {
    let Some(r) = common::renderer(&common::options()) else {
        return;
    };
    let list = raster::devices().expect("devices");
    assert!(!list.is_empty());
    assert!(list.iter().any(|d| d.name == r.device().name));
    let first = &list[0];
    for wanted in [first.index.to_string(), first.name.to_uppercase()] {
        let opts = RasterOptions {
            device: Some(wanted.clone()),
            ..common::options()
        };
        let chosen = raster::Renderer::new(&opts).expect("device by index or name");
        assert_eq!(chosen.device().name, first.name, "{wanted}");
    }
    let opts = RasterOptions {
        device: Some("no such gpu".into()),
        ..common::options()
    };
    match raster::Renderer::new(&opts) {
        Err(RasterError::DeviceNotFound { available, .. }) => {
            assert!(available.contains(&first.name))
        }
        other => panic!("expected DeviceNotFound, got {:?}", other.map(|_| ())),
    }
}

/// Disabled lights never reach the GPU.
#[test]
fn disabled_lights_are_not_uploaded() {
    let mut scene = common::lit_sphere(16, Shading::Gouraud);
    let one = raster::pack_lights(&scene).len();
    scene.lights.push(Light {
        enabled: false,
        ..Light::gl_light0()
    });
    assert_eq!(raster::pack_lights(&scene).len(), one);
}

/// A light given in eye space at the eye-space image of a world-space light lights the scene
/// identically; moving the camera moves an eye light with it, but not a world light.
#[test]
fn eye_space_lights_move_with_the_camera() {
    let Some(mut r) = common::renderer(&common::options()) else {
        return;
    };
    let world = common::lit_sphere(48, Shading::Gouraud);
    let view = world.camera.view();
    let mut eye = world.clone();
    eye.lights[0].space = illum::scene::LightSpace::Eye;
    eye.lights[0].position = view * world.lights[0].position;
    let mut draw = |s: &Scene| {
        let gpu = r.upload(s).unwrap();
        r.render(&gpu).unwrap().rendered.color
    };
    let (a, b) = (draw(&world), draw(&eye));
    let diff = |x: &illum::image::Image, y: &illum::image::Image| {
        x.pixels
            .iter()
            .zip(&y.pixels)
            .map(|(p, q)| (*p - *q).abs().max_element())
            .fold(0.0f32, f32::max)
    };
    assert!(diff(&a, &b) < 1e-5, "{}", diff(&a, &b));
    // Orbit the camera: the sphere looks the same, so only the light's space matters.
    let orbit = |mut s: Scene| {
        s.camera = illum::scene::Camera::LookAt {
            eye: Vec3::new(5.0, 0.0, 0.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fovy_deg: 30.0,
            near: 1.0,
            far: 20.0,
        };
        s
    };
    let (a2, b2) = (draw(&orbit(world)), draw(&orbit(eye)));
    assert!(diff(&b, &b2) < 1e-4, "the eye light followed the camera");
    assert!(diff(&a, &a2) > 0.2, "the world light stayed in the world");
}

/// Shading is chosen per object: an object's override wins over the scene default.
#[test]
fn shading_is_per_object() {
    let Some(mut r) = common::renderer(&common::options()) else {
        return;
    };
    let mut scene = common::lit_sphere(64, Shading::Flat);
    scene.objects[0].mesh = Arc::new(common::uv_sphere(8, 16, 1.0));
    let mut right = scene.objects[0].clone();
    scene.objects[0].transform = Mat4::from_translation(Vec3::new(-1.1, 0.0, 0.0));
    right.transform = Mat4::from_translation(Vec3::new(1.1, 0.0, 0.0));
    scene.objects.push(right);
    let mut draw = |s: &Scene| {
        let gpu = r.upload(s).unwrap();
        r.render(&gpu).unwrap().rendered.color
    };
    let all_flat = draw(&scene);
    let mut all_phong = scene.clone();
    all_phong.settings.shading = Shading::Phong;
    let all_phong = draw(&all_phong);
    scene.objects[1].shading = Some(Shading::Phong);
    let mixed = draw(&scene);
    for y in 0..64 {
        for x in 0..64 {
            let expected = if x < 32 { &all_flat } else { &all_phong };
            assert_eq!(mixed.get(x, y), expected.get(x, y), "pixel {x},{y}");
        }
    }
    assert_ne!(all_flat.get(48, 32), all_phong.get(48, 32));
}

/// Sums beyond the f32 range are held finite in HDR; clamped output stays in [0, 1].
#[test]
fn overflowing_light_stays_finite() {
    let mut scene = common::lit_sphere(32, Shading::Phong);
    scene.lights[0].diffuse = Vec3::splat(3e38);
    scene.lights[0].specular = Vec3::splat(3e38);
    for clamp in [false, true] {
        let opts = RasterOptions {
            clamp,
            ..common::options()
        };
        for shading in [Shading::Phong, Shading::Gouraud] {
            scene.settings.shading = shading;
            let Some(img) = render(&scene, &opts) else {
                return;
            };
            assert!(common::all_finite(&img.color), "{shading:?} clamp {clamp}");
            assert!(
                img.color
                    .pixels
                    .iter()
                    .any(|p| p.x >= if clamp { 1.0 } else { 1e29 })
            );
        }
    }
}
