//! Path tracer benchmarks (divan): BVH build, closest-hit and occlusion rays per second on a
//! ~1M-triangle sphere and on the Cornell box (coherent and incoherent sets, 1 and 2 threads),
//! and the Cornell box render at 256x256: 64 spp uniform (in SIMD lanes and one path at a
//! time) and 45 spp distributed by error (the latter reaches RMSE 0.0065 against Mitsuba's
//! reference; see the ignored test `cbox_time_to_rmse`).
//!
//! Ray sets, chosen to compare with other tracers:
//! - coherent: 1000x1000 pinhole rays from (0,0,4) towards the origin, vertical FOV 39.3077°
//!   (on the Cornell box: its camera, from (0,1,3.9) towards (0,1,0));
//! - incoherent: 1M rays, origins uniform in [-1,1]³ ([-1,1]x[0,2]x[-1,1] for the box),
//!   directions uniform on the sphere.
//!
//! `cargo bench --bench trace`
//!
//! Observed here (2 cores, fastest of 5; `docs/performance.md` has the before/after of each
//! change and every earlier run; `benches/trace_workload.rs` is the repeatable workload;
//! `benches/mitsuba/side_by_side.py` measures Embree through Mitsuba 3 on the same sets).
//! Session 6 ran on an AMD EPYC (Zen 3, AVX2), sessions 1–5 on an Intel Xeon (AVX-512), where
//! the Embree figures were taken; compare within one machine:
//!
//! | set, 2 threads | illum, Intel (session 5) | illum, AMD (session 6) | Embree via Mitsuba, AMD |
//! | --- | --- | --- | --- |
//! | sphere coherent closest hit (packets) | 13.2 M rays/s (21.3–22.0 M) | 9.1 M (16.1–17.4 M) | 18.7 M |
//! | sphere incoherent closest hit | 2.72–3.07 M | 2.31 M | 3.55 M |
//! | cbox coherent closest hit (packets) | 25–30 M (113–124 M) | 21.2 M (67 M) | 32 M |
//! | cbox incoherent closest hit | 21.3 M | 15.8 M | 21.3 M |
//! | sphere occlusion coherent (packets) / incoherent | 14.0 M / 3.47 M | 10.8 M (15.8–16.3 M) / 2.76 M | 34.4 M / 3.66 M |
//! | cbox occlusion coherent (packets) / incoherent | 50.4 M / 34.4 M | 36.5 M (109 M) / 24.4 M | 143 M / 34.9 M |
//! | build, 1M triangles (71 MiB) | 0.34 s | 0.58 s | 0.81 s (scene load) |
//! | cbox_256/uniform-64spp (RMSE 0.0067) | 1.19 s | 2.13–2.41 s | 2.73 s (ldsampler) |
//! | cbox_256/single-paths-64spp (RMSE 0.0067) | 1.87 s | 2.98 s | |
//! | cbox_256/distributed-45spp (RMSE 0.0064) | 0.88 s | 1.57–1.76 s | |
//!
//! On one thread (AMD): single closest hits 4.5 / 1.28 / 10.4 / 8.1 M (sphere coherent,
//! incoherent, cbox coherent, incoherent), packets 7.3–7.7 and 36 M on the coherent sets;
//! occlusion 6.9 / 1.60 / 18.6 / 12.8 M, packets 8.3 and 45 M; build 0.82 s. Incoherent rays gain nothing
//! from packets (their eight rays rarely share a dominant axis, and are traced one by one).

/// The allocator of the `illum` binary (huge pages for large allocations).
#[global_allocator]
static ALLOC: illum::huge_pages::HugePageAlloc = illum::huge_pages::HugePageAlloc;

#[path = "../tests/trace_support/mod.rs"]
mod common;
#[path = "support/ray_sets.rs"]
mod ray_sets;

use ray_sets::{coherent, incoherent, triangles};

use std::sync::OnceLock;

use divan::Bencher;
use divan::counter::ItemsCount;
use glam::Vec3;
use illum::trace::{Accel, TraceOptions, render};
use rayon::prelude::*;

fn main() {
    illum::heap_tuning::keep_freed_heap();
    divan::main();
}

const RAYS: usize = 1_000_000;

fn sphere_tris() -> &'static Vec<[Vec3; 3]> {
    static T: OnceLock<Vec<[Vec3; 3]>> = OnceLock::new();
    T.get_or_init(|| {
        triangles(&[common::object(
            "sphere",
            common::sphere(1.0, 500, 1000, false),
            common::lambert(Vec3::ONE, Vec3::ZERO),
        )])
    })
}

fn cbox_tris() -> &'static Vec<[Vec3; 3]> {
    static T: OnceLock<Vec<[Vec3; 3]>> = OnceLock::new();
    T.get_or_init(|| triangles(&common::cbox_scene(256).objects))
}

fn accel(which: &str) -> &'static Accel {
    static S: OnceLock<Accel> = OnceLock::new();
    static C: OnceLock<Accel> = OnceLock::new();
    match which {
        "sphere" => S.get_or_init(|| Accel::build(sphere_tris()).0),
        _ => C.get_or_init(|| Accel::build(cbox_tris()).0),
    }
}

fn rays(set: &str) -> &'static Vec<(Vec3, Vec3)> {
    static R: [OnceLock<Vec<(Vec3, Vec3)>>; 4] = [const { OnceLock::new() }; 4];
    match set {
        "sphere-coherent" => {
            R[0].get_or_init(|| coherent(RAYS, Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO))
        }
        "sphere-incoherent" => R[1].get_or_init(|| incoherent(RAYS, Vec3::splat(-1.0), Vec3::ONE)),
        "cbox-coherent" => {
            R[2].get_or_init(|| coherent(RAYS, Vec3::new(0.0, 1.0, 3.9), Vec3::new(0.0, 1.0, 0.0)))
        }
        _ => R[3]
            .get_or_init(|| incoherent(RAYS, Vec3::new(-1.0, 0.0, -1.0), Vec3::new(1.0, 2.0, 1.0))),
    }
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool")
}

const SETS: [&str; 4] = [
    "sphere-coherent",
    "sphere-incoherent",
    "cbox-coherent",
    "cbox-incoherent",
];

#[divan::bench(args = [1, 2], sample_count = 5)]
fn build_1m_triangles(bencher: Bencher, threads: usize) {
    let tris = sphere_tris();
    let pool = pool(threads);
    bencher
        .counter(ItemsCount::new(tris.len()))
        .bench(|| pool.install(|| Accel::build(tris)));
}

/// A 16k-triangle sphere, alone or with a unit cube at `z = -far`: the build must not depend on
/// how far (issue 12; before `trace/accel/build_space.rs`, 0.03 s at 1e10 and 50 s at 1e30).
#[divan::bench(args = ["none", "1e10", "1e30", "3.4e38"], sample_count = 5)]
fn build_sphere_with_far_cube(bencher: Bencher, far: &str) {
    let mut tris = triangles(&[common::object(
        "sphere",
        common::sphere(1.0, 64, 128, false),
        common::lambert(Vec3::ONE, Vec3::ZERO),
    )]);
    if let Ok(far) = far.parse::<f32>() {
        let cube = illum::scene::primitives::cube(1.0);
        let at = Vec3::new(0.0, 0.0, -far);
        tris.extend((0..cube.triangle_count()).map(|t| cube.triangle(t).map(|p| p + at)));
    }
    bencher
        .counter(ItemsCount::new(tris.len()))
        .bench(|| Accel::build(&tris));
}

fn trace_set(bencher: Bencher, set: &str, threads: usize, occlusion: bool) {
    let accel = accel(set.split('-').next().unwrap_or("cbox"));
    let rays = rays(set);
    let pool = pool(threads);
    bencher.counter(ItemsCount::new(rays.len())).bench(|| {
        pool.install(|| {
            rays.par_chunks(4096)
                .map(|c| {
                    c.iter()
                        .filter(|(o, d)| {
                            if occlusion {
                                accel.occluded(*o, *d, f32::INFINITY)
                            } else {
                                accel.closest_hit(*o, *d, f32::INFINITY).is_some()
                            }
                        })
                        .count()
                })
                .sum::<usize>()
        })
    });
}

#[divan::bench(consts = [1, 2], args = SETS, sample_count = 5)]
fn closest_hit<const THREADS: usize>(bencher: Bencher, set: &str) {
    trace_set(bencher, set, THREADS, false);
}

#[divan::bench(consts = [1, 2], args = SETS, sample_count = 5)]
fn occlusion<const THREADS: usize>(bencher: Bencher, set: &str) {
    trace_set(bencher, set, THREADS, true);
}

/// Closest hits traced eight at a time ([`Accel::closest_hit8`]): consecutive rays of a set (8
/// neighbouring pixels of a row for the coherent sets) form a packet.
#[divan::bench(consts = [1, 2], args = SETS, sample_count = 5)]
fn closest_hit_packets<const THREADS: usize>(bencher: Bencher, set: &str) {
    trace_packets(bencher, set, THREADS, false);
}

/// Occlusion traced eight at a time ([`Accel::occluded8`]), in the same packets.
#[divan::bench(consts = [1, 2], args = SETS, sample_count = 5)]
fn occlusion_packets<const THREADS: usize>(bencher: Bencher, set: &str) {
    trace_packets(bencher, set, THREADS, true);
}

fn trace_packets(bencher: Bencher, set: &str, threads: usize, occlusion: bool) {
    let accel = accel(set.split('-').next().unwrap_or("cbox"));
    let rays = rays(set);
    let pool = pool(threads);
    bencher.counter(ItemsCount::new(rays.len())).bench(|| {
        pool.install(|| {
            rays.par_chunks(4096)
                .map(|c| {
                    c.chunks_exact(8)
                        .map(|p| {
                            let p: &[(Vec3, Vec3); 8] = p.try_into().expect("8 rays");
                            if occlusion {
                                accel.occluded8(p, f32::INFINITY).count_ones() as usize
                            } else {
                                accel
                                    .closest_hit8(p, f32::INFINITY)
                                    .iter()
                                    .filter(|h| h.is_some())
                                    .count()
                            }
                        })
                        .sum::<usize>()
                })
                .sum::<usize>()
        })
    });
}

/// The whole Cornell box render at 256x256, 2 threads, BVH build included: 64 spp uniform
/// (RMSE 0.0067 against Mitsuba's reference), the same with one path at a time instead of
/// eight in SIMD lanes (`TraceOptions::lanes`, what the lanes save), and 45 spp distributed by
/// estimated error (`TraceOptions::distribute`, RMSE 0.0064: under the 0.0065).
#[divan::bench(
    args = ["uniform-64spp", "single-paths-64spp", "distributed-45spp"],
    sample_count = 5
)]
fn cbox_256(bencher: Bencher, variant: &str) {
    let scene = common::cbox_scene(256);
    let mut opts = TraceOptions::from_scene(&scene);
    opts.distribute = variant.starts_with("distributed");
    opts.lanes = !variant.starts_with("single");
    opts.spp = if opts.distribute { 45 } else { 64 };
    opts.threads = Some(2);
    bencher
        .counter(ItemsCount::new(256usize * 256 * opts.spp as usize))
        .bench(|| render(&scene, &opts).expect("render"));
}

/// What skipping saves: the same Cornell box (128x128, 64 spp) as given; with a negligible
/// specular lobe on every material (K_s = 1e-6: the lobe is sampled and evaluated but adds
/// nothing); and with adaptive sampling (pixels stop at 5 % relative standard error).
#[divan::bench(args = ["as-is", "with-specular-lobe", "adaptive"], sample_count = 5)]
fn cbox_skips(bencher: Bencher, variant: &str) {
    let mut scene = common::cbox_scene(128);
    if variant == "with-specular-lobe" {
        for o in &mut scene.objects {
            o.material.front.specular = Vec3::splat(1e-6);
            o.material.front.shininess = 10.0;
        }
    }
    let mut opts = TraceOptions::from_scene(&scene);
    opts.spp = 64;
    opts.threads = Some(2);
    if variant == "adaptive" {
        opts.adaptive = Some(0.05);
    }
    bencher.bench(|| render(&scene, &opts).expect("render"));
}

/// BVH memory for the 1M-triangle sphere (printed once; divan measures time only).
#[divan::bench(sample_count = 1)]
fn bvh_memory_1m_triangles() -> usize {
    let a = accel("sphere");
    eprintln!(
        "BVH for {} triangles: {:.1} MiB (nodes, triangle blocks, block numbers), {:.1} bytes a \
         triangle",
        a.triangle_count(),
        a.memory_bytes() as f64 / (1 << 20) as f64,
        a.memory_bytes() as f64 / a.triangle_count() as f64
    );
    a.memory_bytes()
}
