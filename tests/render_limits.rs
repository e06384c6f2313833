//! The path tracer's limits end cleanly: a huge time budget behaves as none (`--spp` exact, the
//! same image), a render too large for the memory at hand is refused with the sizes named, an
//! absurd thread count is capped, and Inf-sized emission writes finite EXR layers.

#[path = "cli_support/mod.rs"]
mod cli_support;

use std::process::Command;
use std::time::Duration;

use cli_support::{illum, scene};
use illum::scene::Scene;
use illum::trace::{self, StopReason, TraceOptions};

fn small_scene() -> Scene {
    let mut s = illum::scene::default_scene();
    s.settings.width = 24;
    s.settings.height = 16;
    s
}

/// `--spp 4` with budgets of 1000 hours and of the largest Duration gives exactly 4 samples in
/// every pixel and the very image of no budget (it gave 4 to 9, the sample indices restarting
/// when `done + fit` overflowed).
#[test]
fn huge_time_budgets_keep_spp_exact() {
    let scene = small_scene();
    let mut opts = TraceOptions::from_scene(&scene);
    opts.spp = 4;
    let plain = trace::render(&scene, &opts).unwrap();
    for budget in [
        Duration::from_secs(1000 * 3600),
        Duration::from_secs(u64::MAX),
        Duration::MAX,
    ] {
        opts.time_budget = Some(budget);
        let out = trace::render(&scene, &opts).unwrap();
        let s = &out.stats;
        assert_eq!((s.spp_min, s.spp_max), (4, 4), "{budget:?}");
        assert_eq!(s.stop, StopReason::Spp);
        assert_eq!(out.rendered, plain.rendered, "{budget:?}");
    }
}

/// The same through the command line, with the largest `--time` humantime reads: it stops.
#[test]
fn cli_time_of_u64_max_seconds_stops_at_spp() {
    let dir = tempfile::tempdir().unwrap();
    for time in ["1000h", "18446744073709551615s"] {
        let o = illum(
            &[
                "render",
                &scene("default.toml"),
                "--mode",
                "global",
                "--width",
                "16",
                "--height",
                "16",
                "--spp",
                "4",
                "--time",
                time,
                "--no-progress",
                "-o",
                "x.exr",
            ],
            dir.path(),
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{time}: {err}");
        let image = illum::image::read_exr(dir.path().join("x.exr")).unwrap();
        let samples = image.layers.iter().find(|l| l.name == "samples").unwrap();
        assert!(samples.data.iter().all(|&n| n == 4.0), "{time}");
    }
}

/// Under an address-space limit of 3 GB an 8192² EXR render (about 15.5 GiB of film and output)
/// is refused before it starts, naming the size, the need and the limit.
#[test]
fn render_too_large_for_memory_is_refused_with_the_sizes() {
    let dir = tempfile::tempdir().unwrap();
    let cmd = format!(
        "ulimit -v 3000000 && exec '{}' render '{}' --mode global --width 8192 --height 8192 \
         --spp 1 --no-progress -o big.exr",
        env!("CARGO_BIN_EXE_illum"),
        scene("default.toml")
    );
    let o = Command::new("sh")
        .args(["-c", &cmd])
        .current_dir(dir.path())
        .env_remove("RUST_LOG")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    for part in ["not enough memory", "8192x8192", "15.5 GiB", "RLIMIT_AS"] {
        assert!(err.contains(part), "{part} missing: {err}");
    }
    assert!(!dir.path().join("big.exr").exists());
}

/// 100000 threads are capped at the cores (it took over 20 s to build the BVH), with a warning,
/// and the image is the one of the default thread count.
#[test]
fn absurd_thread_counts_are_capped() {
    let scene = small_scene();
    let mut opts = TraceOptions::from_scene(&scene);
    opts.spp = 2;
    let plain = trace::render(&scene, &opts).unwrap();
    opts.threads = Some(100_000);
    let start = std::time::Instant::now();
    let out = trace::render(&scene, &opts).unwrap();
    assert!(
        start.elapsed() < Duration::from_secs(10),
        "{:?}",
        start.elapsed()
    );
    assert_eq!(out.rendered, plain.rendered);
}

/// Emission of 3e38 (the direct and indirect sums and the variance overflowed f32) and a light
/// of 1e30 (the variance did) write EXR layers without one NaN or infinity.
#[test]
fn huge_emission_gives_finite_layers() {
    for emission in [3e38f32, 1e30] {
        let mut scene = small_scene();
        for o in &mut scene.objects {
            o.material.front.emission = glam::Vec3::splat(emission);
        }
        let mut opts = TraceOptions::from_scene(&scene);
        opts.spp = 8;
        let out = trace::render(&scene, &opts).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("e.exr");
        illum::image::write_exr(
            &out.rendered.color,
            &out.rendered.layers,
            &path,
            &illum::image::ExrOptions::default(),
        )
        .unwrap();
        let back = illum::image::read_exr(&path).unwrap();
        assert!(back.color.pixels.iter().all(|p| p.is_finite()));
        for l in &back.layers {
            assert!(
                l.data.iter().all(|v| v.is_finite()),
                "{emission}: {}",
                l.name
            );
        }
        let direct = back.layers.iter().find(|l| l.name == "direct").unwrap();
        assert!(
            direct.data.iter().any(|&v| v >= emission * 0.5),
            "the emitter is seen: {emission}"
        );
    }
}

/// A render cancelled in the middle of a pass keeps in every pixel a contiguous prefix of its
/// samples: a pixel with `n` samples is bit for bit the pixel of an `n`-spp render, and the
/// `samples` layer holds the counts (the cancelled pass left pixels at different counts).
#[test]
fn a_cancelled_pass_leaves_each_pixel_a_prefix_of_its_samples() {
    use std::sync::Arc;
    use std::sync::atomic::{AtomicBool, Ordering};

    let mut scene = illum::scene::default_scene();
    scene.settings.width = 48;
    scene.settings.height = 48;
    let mut opts = TraceOptions::from_scene(&scene);
    opts.spp = 64;
    opts.threads = Some(1);
    let start = std::time::Instant::now();
    trace::render(&scene, &opts).unwrap();
    let whole = start.elapsed();
    // The last pass (32 to 64) is half the work: a cancel at 3/4 falls inside it. Retried
    // with other delays should a loaded machine put it between passes.
    for f in [0.75, 0.6, 0.85, 0.7, 0.8] {
        let flag = Arc::new(AtomicBool::new(false));
        opts.cancel = Some(flag.clone());
        let out = std::thread::scope(|s| {
            s.spawn(|| {
                std::thread::sleep(whole.mul_f64(f));
                flag.store(true, Ordering::Relaxed);
            });
            trace::render(&scene, &opts).unwrap()
        });
        let counts = &out
            .rendered
            .layers
            .iter()
            .find(|l| l.name == "samples")
            .unwrap()
            .data;
        let mut distinct: Vec<u32> = counts.iter().map(|&c| c as u32).collect();
        distinct.sort();
        distinct.dedup();
        if distinct.len() < 2 {
            continue;
        }
        assert_eq!(out.stats.stop, StopReason::Cancelled);
        assert_eq!(
            (out.stats.spp_min, out.stats.spp_max),
            (distinct[0], *distinct.last().unwrap())
        );
        for &n in &distinct {
            let mut full = opts.clone();
            full.cancel = None;
            full.spp = n;
            let reference = trace::render(&scene, &full).unwrap();
            for (i, &c) in counts.iter().enumerate() {
                if c as u32 == n {
                    assert_eq!(
                        out.rendered.color.pixels[i], reference.rendered.color.pixels[i],
                        "pixel {i} with {n} samples"
                    );
                }
            }
        }
        return;
    }
    panic!("no cancel fell inside a pass");
}
