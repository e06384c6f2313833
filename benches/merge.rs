//! `illum merge`'s library path: [`illum::shard::merge`] (read and check the partial EXRs,
//! rebuild each pixel's canonical sums, convert them as the film does) and the write of the
//! merged EXR with its AOV layers, for N = 2, 8 and 32 parts of a tiled render (`--tile I/N`:
//! the parts add up to one image) and of a sample-range render (`--samples A..B`: every part
//! is the whole image) at 128² and 512². It prints seconds per part (merge and write) and the
//! merge's seconds per part-megapixel (the parts' pixels added up), the fastest of
//! `MERGE_BENCH_RUNS` runs (default 3: the machine is shared), in wall seconds and in the
//! process's CPU seconds (user + system, all threads, from `/proc/self/stat` at 10 ms
//! resolution): on a loaded machine the CPU time says what the work costs, the wall time what
//! waiting for a core added. The last column is the CPU time of writing the N parts
//! (including making their synthetic sums, a small part of it), what the shards spend on
//! their partial EXRs together.
//!
//! The parts are written by [`illum::shard::write_partial`] from synthetic sums shaped like a
//! render's (1024 spp, one canonical piece a pixel, f64 sums whose low bits are as random as
//! a path tracer's), so that the EXR compression sees data as hard as a real shard's.
//!
//! `cargo bench --bench merge` (the release profile; for quick runs
//! `CARGO_PROFILE_BENCH_LTO=thin CARGO_PROFILE_BENCH_CODEGEN_UNITS=16`).
//! Results and the machine: docs/distributed.md, "Measurements".

use std::path::{Path, PathBuf};
use std::time::Instant;

use glam::Vec3;
use illum::image::{ExrOptions, PngOptions, write_image};
use illum::shard::{ShardHeader, merge, tile_rows, write_partial};
use illum::trace::{ShardOutput, Span, Sums, canonical_spans};

const SPP: u32 = 1024;

/// A pixel's sums over `samples` of a smooth image with noise (a cheap integer hash).
fn sums(x: u32, y: u32, samples: Span) -> Sums {
    let n = samples.1 - samples.0;
    let mut h = (x as u64) << 32 ^ (y as u64) << 12 ^ samples.0 as u64;
    let mut noise = || {
        h = h
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .wrapping_add(0x632B_E59B_D9B4_E019);
        (h >> 11) as f64 / (1u64 << 53) as f64
    };
    let base = 0.2 + 0.6 * ((x as f64 * 0.05).sin() * (y as f64 * 0.03).cos()).abs();
    let mut s = Sums::default();
    for c in 0..3 {
        let mean = base * (0.8 + 0.4 * noise());
        s.sum[c] = mean * n as f64;
        s.sum_sq[c] = mean * mean * n as f64 * (1.0 + noise());
        s.direct[c] = s.sum[c] * 0.5;
    }
    s.lum_sq = s.sum_sq[1];
    s.albedo = Vec3::splat(base as f32 * n as f32);
    s.normal = Vec3::new(0.0, 0.0, n as f32);
    s.position = Vec3::new(x as f32, y as f32, 1.0) * n as f32;
    s.depth = 3.0 * n as f32;
    s.count = n;
    s.hits = n;
    s
}

fn header(size: u32, samples: Span, tile: (u32, u32)) -> ShardHeader {
    ShardHeader {
        scene_hash: 0x1234_5678_9abc_def0,
        scene_name: "bench".into(),
        seed: 1,
        width: size,
        height: size,
        settings: "max_depth 5, clamp None, keep_ambient false, lanes true".into(),
        spp: SPP,
        samples,
        tile,
        alpha_miss: 0.0,
        view: glam::Mat4::IDENTITY.to_cols_array(),
        projection: glam::Mat4::IDENTITY.to_cols_array(),
        seconds: 1.0,
    }
}

/// Writes part `i` of `n` into `dir`: row band `i/n` of all samples, or samples
/// `[i·SPP/n, (i+1)·SPP/n)` of every row.
fn write_part(dir: &Path, size: u32, tiled: bool, i: u32, n: u32) -> PathBuf {
    let (samples, tile) = if tiled {
        ((0, SPP), (i, n))
    } else {
        ((i * SPP / n, (i + 1) * SPP / n), (0, 1))
    };
    let h = header(size, samples, tile);
    let (r0, r1) = tile_rows(tile.0, tile.1, size);
    let spans = canonical_spans(samples.0, samples.1);
    let sums = (r0..r1)
        .flat_map(|y| (0..size).map(move |x| (x, y)))
        .flat_map(|(x, y)| spans.iter().map(move |&s| sums(x, y, s)))
        .collect();
    let out = ShardOutput {
        spans,
        sums,
        lanes: true,
        setup_time: Default::default(),
        time: Default::default(),
        rays: 0,
    };
    let path = dir.join(format!("part-{i}.exr"));
    write_partial(&path, &h, &out).expect("write a part");
    path
}

/// The process's user + system CPU time so far, in seconds (Linux; 0 elsewhere).
fn cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    // Fields 14 and 15 (utime, stime) in clock ticks of 1/100 s, after the `(comm)` field.
    let after = stat.rsplit_once(')').map_or("", |(_, rest)| rest);
    let ticks: Vec<f64> = after
        .split_whitespace()
        .skip(11)
        .take(2)
        .filter_map(|t| t.parse().ok())
        .collect();
    ticks.iter().sum::<f64>() / 100.0
}

fn main() {
    let runs: usize = std::env::var("MERGE_BENCH_RUNS")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(3);
    println!(
        "{:<8} {:>5} {:>6} {:>8} {:>8} {:>8} {:>9} {:>9} {:>10} {:>12} {:>12} {:>14}",
        "kind",
        "size",
        "parts",
        "part MP",
        "merge s",
        "write s",
        "merge cpu",
        "write cpu",
        "s / part",
        "s / part-MP",
        "cpu / p-MP",
        "part write cpu"
    );
    for size in [128u32, 512] {
        for tiled in [true, false] {
            for n in [2u32, 8, 32] {
                let dir = tempfile::tempdir().unwrap();
                // What the shards spend writing their parts (once: the parts are needed).
                let cpu0 = cpu_seconds();
                let parts: Vec<PathBuf> = (0..n)
                    .map(|i| write_part(dir.path(), size, tiled, i, n))
                    .collect();
                let cpu_parts = cpu_seconds() - cpu0;
                let out = dir.path().join("merged.exr");
                let (mut best_merge, mut best_write) = (f64::MAX, f64::MAX);
                let (mut cpu_merge, mut cpu_write) = (f64::MAX, f64::MAX);
                for _ in 0..runs {
                    let (start, cpu0) = (Instant::now(), cpu_seconds());
                    let merged = merge(&parts, true).expect("merge");
                    let (merged_at, cpu1) = (Instant::now(), cpu_seconds());
                    let exr = ExrOptions {
                        alpha: true,
                        ..ExrOptions::default()
                    };
                    write_image(&merged.rendered, &out, &PngOptions::default(), &exr)
                        .expect("write the merged image");
                    best_merge = best_merge.min((merged_at - start).as_secs_f64());
                    best_write = best_write.min(merged_at.elapsed().as_secs_f64());
                    cpu_merge = cpu_merge.min(cpu1 - cpu0);
                    cpu_write = cpu_write.min(cpu_seconds() - cpu1);
                }
                let image_mp = f64::from(size * size) / 1e6;
                let part_mp = if tiled { image_mp } else { image_mp * n as f64 };
                let total = best_merge + best_write;
                println!(
                    "{:<8} {:>5} {:>6} {:>8.3} {:>8.3} {:>8.3} {:>9.2} {:>9.2} {:>10.4} {:>12.3} {:>12.3} {:>14.2}",
                    if tiled { "tiles" } else { "samples" },
                    size,
                    n,
                    part_mp,
                    best_merge,
                    best_write,
                    cpu_merge,
                    cpu_write,
                    total / n as f64,
                    best_merge / part_mp,
                    cpu_merge / part_mp,
                    cpu_parts
                );
            }
        }
    }
}
