//! Lane paths against scalar paths.

use super::*;
use crate::scene::Scene;
use crate::trace::camera::Camera;
use crate::trace::integrator::{Integrator, PathSample};
use crate::trace::sampler::Sampler;

/// Traces the eight camera paths whose rays are `rays` and whose first hits are known; the
/// sampler has given the pixel positions. No lane is refilled ([`stream`] does that): the
/// reference the stream is tested against.
#[target_feature(enable = "avx2")]
fn trace8(
    integ: &Integrator,
    lanes: &LaneScene,
    rays: &[(Vec3, Vec3); 8],
    first: &[Option<Hit>; 8],
    samplers: &[Sampler; 8],
) -> [PathSample; 8] {
    let mut flight = Flight::new();
    for (k, (ray, hit)) in rays.iter().zip(first).enumerate() {
        flight.start(k, *ray, *hit, &samplers[k]);
    }
    let mut out = [PathSample::default(); 8];
    while flight.busy() != 0 {
        let ended = flight.step(integ, lanes);
        flight.finish(ended, |k, s| out[k] = s);
    }
    out
}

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
            let got = unsafe { trace8(&integ, &lane_scene, &rays, &hits, &lanes) };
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

/// Jobs of every pixel of `scene`: pixel `i` gets `1 + (7 i mod 20)` samples from index 8, so
/// that pixels end in the middle of a group of eight.
fn jobs(scene: &Scene) -> Vec<crate::trace::paths::Job> {
    let w = scene.settings.width;
    (0..w * scene.settings.height)
        .flat_map(|pixel| {
            (8..9 + (7 * pixel) % 20).map(move |sample| crate::trace::paths::Job {
                x: pixel % w,
                y: pixel / w,
                pixel,
                sample,
            })
        })
        .collect()
}

/// The paths of `jobs` through the refilling stream, handed back in order, and how busy
/// the lanes were; with `refill` false, the stream is given eight samples at a time, so no
/// lane ever takes a second path (the lanes before the stream).
fn streamed(
    scene: &Scene,
    jobs: &[crate::trace::paths::Job],
    refill: bool,
) -> (Vec<PathSample>, crate::trace::paths::Occupancy) {
    let geo = Geometry::new(scene).expect("geometry");
    let lights = Lights::new(scene, &geo);
    let integ = Integrator::new(scene, &geo, &lights, scene.settings.max_depth, false);
    let lane_scene = LaneScene::new(&geo, &lights, false, scene.light_model.lighting)
        .expect("the Cornell box runs in lanes");
    let camera = Camera::new(scene);
    let mut out = Vec::new();
    let mut busy = crate::trace::paths::Occupancy::default();
    let chunk = if refill { jobs.len() } else { 8 };
    for part in jobs.chunks(chunk) {
        let mut it = part.iter().copied();
        // SAFETY: a `LaneScene` exists only where the CPU has AVX2.
        let o = unsafe {
            stream::trace_jobs(
                &integ,
                &lane_scene,
                &camera,
                1,
                || it.next(),
                |s| out.push(s),
            )
        };
        busy.slots += o.slots;
        busy.busy += o.busy;
    }
    (out, busy)
}

/// A sample's path is the same bits whichever lane traces it and whatever paths share the
/// lanes with it: the refilling stream against [`trace8`] (the eight lanes started together,
/// as before the stream), sample by sample, pixels of odd sample counts sharing groups.
#[test]
fn refilled_lanes_trace_the_paths_of_lanes_started_together() {
    if !std::arch::is_x86_feature_detected!("avx2") {
        return;
    }
    for scene in variations() {
        let jobs = jobs(&scene);
        let (got, _) = streamed(&scene, &jobs, true);
        assert_eq!(got.len(), jobs.len());
        let geo = Geometry::new(&scene).expect("geometry");
        let lights = Lights::new(&scene, &geo);
        let integ = Integrator::new(&scene, &geo, &lights, scene.settings.max_depth, false);
        let lane_scene = LaneScene::new(&geo, &lights, false, true).expect("lanes");
        let camera = Camera::new(&scene);
        for (g, group) in jobs.chunks(8).enumerate() {
            let mut samplers: [Sampler; 8] = std::array::from_fn(|k| {
                let j = group[k.min(group.len() - 1)];
                Sampler::new(j.pixel, j.sample, 1)
            });
            let rays = std::array::from_fn(|k| {
                let j = group[k.min(group.len() - 1)];
                camera.ray(j.x, j.y, samplers[k].next_2d())
            });
            let hits = geo.accel.closest_hit8(&rays, f32::INFINITY);
            // SAFETY: a `LaneScene` exists only where the CPU has AVX2.
            let want = unsafe { trace8(&integ, &lane_scene, &rays, &hits, &samplers) };
            for (k, w) in want.iter().take(group.len()).enumerate() {
                let s = &got[g * 8 + k];
                let bits = |p: &PathSample| {
                    format!(
                        "{:?}",
                        (
                            [p.radiance, p.direct, p.albedo, p.normal, p.position]
                                .map(|v| v.to_array().map(f32::to_bits)),
                            p.depth.to_bits(),
                            p.hit,
                            p.rays
                        )
                    )
                };
                assert_eq!(bits(s), bits(w), "job {:?}", group[k]);
            }
        }
    }
}

/// The point of the stream: a lane whose path ended takes the next sample, so nearly every
/// lane slot holds a path, where eight paths started together leave about a third empty.
#[test]
fn refilled_lanes_are_busy() {
    if !std::arch::is_x86_feature_detected!("avx2") {
        return;
    }
    let scene = cbox();
    let jobs = jobs(&scene);
    let share = |o: crate::trace::paths::Occupancy| o.busy as f64 / o.slots as f64;
    let refilled = share(streamed(&scene, &jobs, true).1);
    let together = share(streamed(&scene, &jobs, false).1);
    eprintln!("lane slots busy: {refilled:.3} refilled, {together:.3} started together");
    assert!(refilled > 0.95, "{refilled}");
    assert!(together < 0.8, "{together}");
}
