//! Lane paths against scalar paths.

use super::*;
use crate::scene::Scene;
use crate::trace::camera::Camera;
use crate::trace::sampler::Sampler;

fn cbox() -> Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/cbox-area.toml");
    let mut scene = crate::scene::load_scene(&path).expect("cbox-area scene");
    scene.settings.width = 24;
    scene.settings.height = 24;
    scene
}

/// Every pixel's first eight paths, in lanes and one by one.
fn both_ways(scene: &Scene) -> Vec<(PathSample, PathSample)> {
    let geo = Geometry::new(scene).expect("geometry");
    let lights = Lights::new(scene, &geo);
    let integ = Integrator::new(scene, &geo, &lights, scene.settings.max_depth, false);
    let lane_scene = LaneScene::new(&geo, &lights, false, scene.light_model.lighting)
        .expect("the Cornell box runs in lanes");
    let camera = Camera::new(scene);
    let (w, h) = (scene.settings.width, scene.settings.height);
    let mut pairs = Vec::new();
    for index in 0..w * h {
        let (x, y) = (index % w, index / w);
        for first in [0, 8, 64] {
            let mut lanes: [Sampler; 8] =
                std::array::from_fn(|k| Sampler::new(index, first + k as u32, 1));
            let mut scalar = lanes.clone();
            let rays = std::array::from_fn(|k| camera.ray(x, y, lanes[k].next_2d()));
            scalar.iter_mut().for_each(|s| {
                s.next_2d();
            });
            let hits = geo.accel.closest_hit8(&rays, f32::INFINITY);
            // SAFETY: a `LaneScene` exists only where the CPU has AVX2.
            let got = unsafe {
                let mut sampler = Sampler8::from_lanes(&lanes).expect("one pixel's streams");
                trace8(&integ, &lane_scene, &rays, &hits, &mut sampler)
            };
            for k in 0..8 {
                let want = integ.trace_from(rays[k].0, rays[k].1, hits[k], &mut scalar[k]);
                pairs.push((got[k], want));
            }
        }
    }
    pairs
}

/// The Cornell box plus a smooth diffuse sphere, a smooth emissive sphere of many
/// triangles (more emitters than the lanes' comparison pick takes), two-sided lighting
/// with other colours behind, and a low depth limit.
fn variations() -> Vec<Scene> {
    use crate::scene::{FacedMaterial, Material, Object, Shading, primitives};
    use glam::Mat4;
    let plain = cbox();
    let mut extra = cbox();
    extra.light_model.two_sided = true;
    let lambert = |kd: Vec3, e: Vec3| Material {
        ambient: Vec3::ZERO,
        diffuse: kd,
        specular: Vec3::ZERO,
        emission: e,
        shininess: 0.0,
        alpha: 1.0,
        ..Default::default()
    };
    for (name, centre, radius, front, back) in [
        (
            "ball",
            Vec3::new(-0.4, 0.4, 0.3),
            0.3,
            lambert(Vec3::new(0.2, 0.5, 0.8), Vec3::ZERO),
            lambert(Vec3::splat(0.3), Vec3::ZERO),
        ),
        (
            "lamp",
            Vec3::new(0.5, 1.5, -0.3),
            0.15,
            lambert(Vec3::splat(0.5), Vec3::new(2.0, 3.0, 4.0)),
            lambert(Vec3::splat(0.1), Vec3::new(1.0, 0.0, 0.0)),
        ),
    ] {
        extra.objects.push(Object {
            name: name.to_string(),
            mesh: std::sync::Arc::new(primitives::uv_sphere(6, 12, 1.0)),
            material: FacedMaterial { front, back },
            transform: Mat4::from_translation(centre) * Mat4::from_scale(Vec3::splat(radius)),
            shading: Some(Shading::Phong),
        });
    }
    let mut shallow = cbox();
    shallow.settings.max_depth = 3;
    vec![plain, extra, shallow]
}

#[test]
fn lanes_trace_the_scalar_paths() {
    if !std::arch::is_x86_feature_detected!("avx2") {
        eprintln!("no AVX2 on this CPU: paths are never traced in lanes");
        return;
    }
    for (v, scene) in variations().iter().enumerate() {
        let pairs = both_ways(scene);
        let close =
            |a: Vec3, b: Vec3| (a - b).abs().max_element() <= 1e-5 * (1.0 + b.abs().max_element());
        let mut differ = 0;
        for (got, want) in &pairs {
            assert_eq!(got.hit, want.hit);
            assert_eq!(got.albedo, want.albedo);
            assert!(
                close(got.normal, want.normal),
                "{} vs {}",
                got.normal,
                want.normal
            );
            assert!((got.depth - want.depth).abs() <= 1e-6 * want.depth);
            if !(close(got.radiance, want.radiance)
                && close(got.direct, want.direct)
                && got.rays == want.rays)
            {
                differ += 1;
            }
        }
        // A rounding difference may flip one branch of a long path, rarely.
        assert!(
            differ * 1000 <= pairs.len(),
            "scene {v}: {differ} of {} paths differ",
            pairs.len()
        );
    }
}
