//! A fixed, single-threaded path tracer workload for repeatable measurement on a shared machine:
//! run it under `valgrind --tool=callgrind` (instruction counts do not depend on other load) and
//! compare before and after a change. It prints a checksum of the results (hits, summed
//! distances, the image mean) so that a change in speed can be told apart from a change in
//! answers.
//!
//! ```text
//! cargo bench --bench trace_workload --no-run
//! valgrind --tool=callgrind target/release/deps/trace_workload-* <rays|build|render> [n]
//! ```
//! - `rays [n] [cbox|sphere]`: `n` (default 100 000) coherent and incoherent closest-hit and
//!   occlusion rays on the Cornell box and on a 160k-triangle sphere (the benchmark's ray sets,
//!   scaled down), or on one of the two;
//! - `packet-rays [n] [cbox|sphere]`: the same rays and checksums, traced eight at a time
//!   (consecutive rays form a packet);
//! - `build [stacks]`: the BVH of a `stacks x 2·stacks` sphere (default 200: 160k triangles);
//! - `render [spp]`: the Cornell box at 64x64, `spp` (default 16) samples per pixel;
//! - `incoherent`: not for callgrind: the benchmark's 1M incoherent rays against its
//!   1M-triangle sphere on 2 threads, best of 5 passes, in rays per second;
//! - `packets [n]`: `n` (default 1M) coherent Cornell box rays traced eight at a time (a row's
//!   neighbouring pixels), printing a checksum and, not under callgrind, rays per second;
//! - `sphere-packets [n]`: not for callgrind: `n` (default 1M) coherent rays against the
//!   1M-triangle sphere, eight at a time on one thread, closest hit and occlusion, best of 5;
//! - `cbox [spp] [distribute] [scalar]`: not for callgrind: `cbox-area` at 256x256 on 2 threads,
//!   `spp` (default 64), with error-driven allocation, or with one path at a time instead of
//!   eight in SIMD lanes, printing wall time, CPU time and RMSE against Mitsuba's reference.

/// The allocator of the `illum` binary (huge pages for large allocations).
#[global_allocator]
static ALLOC: illum::huge_pages::HugePageAlloc = illum::huge_pages::HugePageAlloc;

#[path = "../tests/trace_support/mod.rs"]
mod common;
#[path = "support/ray_sets.rs"]
mod ray_sets;

use ray_sets::{coherent, incoherent, triangles};

use glam::Vec3;
use illum::trace::{Accel, TraceOptions, render};

fn sphere(stacks: u32) -> Vec<[Vec3; 3]> {
    triangles(&[common::object(
        "sphere",
        common::sphere(1.0, stacks, 2 * stacks, false),
        common::lambert(Vec3::ONE, Vec3::ZERO),
    )])
}

fn trace(name: &str, accel: &Accel, rays: &[(Vec3, Vec3)]) {
    let (mut hits, mut sum_t, mut occluded) = (0usize, 0f64, 0usize);
    for &(o, d) in rays {
        if let Some(h) = accel.closest_hit(o, d, f32::INFINITY) {
            hits += 1;
            sum_t += h.t as f64;
        }
        occluded += accel.occluded(o, d, f32::INFINITY) as usize;
    }
    println!("{name}: {hits} hits, sum t {sum_t:.6}, {occluded} occluded");
}

/// [`trace`] for the rays in packets of eight ([`Accel::closest_hit8`], [`Accel::occluded8`]).
fn trace_packets(name: &str, accel: &Accel, rays: &[(Vec3, Vec3)]) {
    let (mut hits, mut sum_t, mut occluded) = (0usize, 0f64, 0u32);
    for p in rays.chunks_exact(8) {
        let p: &[(Vec3, Vec3); 8] = p.try_into().expect("8 rays");
        for h in accel.closest_hit8(p, f32::INFINITY).into_iter().flatten() {
            hits += 1;
            sum_t += h.t as f64;
        }
        occluded += accel.occluded8(p, f32::INFINITY).count_ones();
    }
    println!("{name} packets: {hits} hits, sum t {sum_t:.6}, {occluded} occluded");
}

/// Millions of rays per second of the fastest of five passes of `trace` over `rays` rays (each
/// pass returns its hit count, kept from being optimised away).
fn best_rate(rays: usize, mut trace: impl FnMut() -> usize) -> f64 {
    (0..5)
        .map(|_| {
            let start = std::time::Instant::now();
            std::hint::black_box(trace());
            rays as f64 / start.elapsed().as_secs_f64() / 1e6
        })
        .fold(0.0, f64::max)
}

fn main() {
    illum::heap_tuning::keep_freed_heap();
    let args: Vec<String> = std::env::args().collect();
    let what = args.get(1).map(String::as_str).unwrap_or("rays");
    let n: Option<usize> = args.get(2).and_then(|a| a.parse().ok());
    match what {
        "build" => {
            let tris = sphere(n.unwrap_or(200) as u32);
            let (accel, _) = Accel::build(&tris);
            eprintln!(
                "{}",
                std::fs::read_to_string("/proc/self/smaps_rollup").unwrap_or_default()
            );
            println!(
                "{} triangles, {} bytes, {:?}",
                accel.triangle_count(),
                accel.memory_bytes(),
                accel.build_time
            );
        }
        "render" => {
            let scene = common::cbox_scene(64);
            let mut opts = TraceOptions::from_scene(&scene);
            opts.spp = n.unwrap_or(16) as u32;
            opts.threads = Some(1);
            let out = render(&scene, &opts).expect("render");
            println!(
                "{} rays, mean {:?}",
                out.stats.rays,
                common::mean_rgb(&out.rendered.color)
            );
        }
        "cbox" => {
            let reference = common::cbox_reference();
            let scene = common::cbox_scene(256);
            let mut opts = TraceOptions::from_scene(&scene);
            opts.spp = n.unwrap_or(64) as u32;
            opts.threads = Some(2);
            let flags = args.get(3..).unwrap_or_default();
            opts.distribute = flags.iter().any(|a| a == "distribute");
            opts.lanes = !flags.iter().any(|a| a == "scalar");
            let cpu0 = cpu_seconds();
            let out = render(&scene, &opts).expect("render");
            println!(
                "cbox-area 256x256 {} spp{}{}, 2 threads: RMSE {:.5} in {:.3} s wall, {:.2} CPU-s, \
                 {:.1} Mrays/s",
                opts.spp,
                if opts.distribute {
                    format!(" (distributed, mean {:.2})", out.stats.spp_mean)
                } else {
                    String::new()
                },
                if opts.lanes { "" } else { ", scalar" },
                common::rmse(&out.rendered.color, &reference),
                out.stats.time.as_secs_f64(),
                cpu_seconds() - cpu0,
                out.stats.rays_per_s / 1e6
            );
        }
        "incoherent" => {
            use rayon::prelude::*;
            let accel = Accel::build(&sphere(500)).0;
            let rays = incoherent(1_000_000, Vec3::splat(-1.0), Vec3::ONE);
            let best = best_rate(rays.len(), || {
                rays.par_chunks(4096)
                    .map(|c| {
                        c.iter()
                            .filter(|(o, d)| accel.closest_hit(*o, *d, f32::INFINITY).is_some())
                            .count()
                    })
                    .sum()
            });
            println!("sphere-incoherent: {best:.3} M rays/s");
        }
        "packets" => {
            let n = n.unwrap_or(1_000_000);
            let cbox = Accel::build(&triangles(&common::cbox_scene(64).objects)).0;
            let rays = coherent(n, Vec3::new(0.0, 1.0, 3.9), Vec3::new(0.0, 1.0, 0.0));
            let (mut hits, mut sum_t) = (0usize, 0f64);
            let start = std::time::Instant::now();
            for p in rays.chunks_exact(8) {
                let p: &[(Vec3, Vec3); 8] = p.try_into().expect("8 rays");
                for h in cbox.closest_hit8(p, f32::INFINITY).into_iter().flatten() {
                    hits += 1;
                    sum_t += h.t as f64;
                }
            }
            println!(
                "cbox-coherent packets: {hits} hits, sum t {sum_t:.6}, {:.1} M rays/s",
                rays.len() as f64 / start.elapsed().as_secs_f64() / 1e6
            );
        }
        "sphere-packets" => {
            let sphere = Accel::build(&sphere(500)).0;
            let rays = coherent(n.unwrap_or(1_000_000), Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO);
            for occlusion in [false, true] {
                let best = best_rate(rays.len(), || {
                    rays.chunks_exact(8)
                        .map(|p| {
                            let p: &[(Vec3, Vec3); 8] = p.try_into().expect("8 rays");
                            if occlusion {
                                sphere.occluded8(p, f32::INFINITY).count_ones() as usize
                            } else {
                                sphere
                                    .closest_hit8(p, f32::INFINITY)
                                    .iter()
                                    .flatten()
                                    .count()
                            }
                        })
                        .sum()
                });
                let query = if occlusion {
                    "occlusion"
                } else {
                    "closest hit"
                };
                println!("sphere-coherent packets, 1 thread, {query}: {best:.2} M rays/s");
            }
        }
        _ => {
            let n = n.unwrap_or(100_000);
            let only = args.get(3).map(String::as_str);
            let trace: fn(&str, &Accel, &[(Vec3, Vec3)]) = if what == "packet-rays" {
                trace_packets
            } else {
                trace
            };
            if only != Some("sphere") {
                let cbox = Accel::build(&triangles(&common::cbox_scene(64).objects)).0;
                let eye_box = (Vec3::new(0.0, 1.0, 3.9), Vec3::new(0.0, 1.0, 0.0));
                let lo_box = (Vec3::new(-1.0, 0.0, -1.0), Vec3::new(1.0, 2.0, 1.0));
                trace("cbox-coherent", &cbox, &coherent(n, eye_box.0, eye_box.1));
                trace("cbox-incoherent", &cbox, &incoherent(n, lo_box.0, lo_box.1));
            }
            if only == Some("cbox") {
                return;
            }
            let sph = Accel::build(&sphere(200)).0;
            trace(
                "sphere-coherent",
                &sph,
                &coherent(n, Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO),
            );
            trace(
                "sphere-incoherent",
                &sph,
                &incoherent(n, Vec3::splat(-1.0), Vec3::ONE),
            );
        }
    }
}

/// User + system CPU seconds of this process (Linux; 0 elsewhere).
fn cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    let fields: Vec<f64> = stat
        .rsplit(')')
        .next()
        .unwrap_or("")
        .split_whitespace()
        .skip(11)
        .take(2)
        .filter_map(|f| f.parse().ok())
        .collect();
    fields.iter().sum::<f64>() / 100.0
}
