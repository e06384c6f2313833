//! The Cornell box against Mitsuba 3's 32768-spp reference (tests/data/cbox-area): the image
//! mean agrees, the error falls at least as fast as 1/√spp, and a per-pixel Z-test against the
//! reference passes (Mitsuba's own render test: Šidák-corrected, ≥ 99.75 % of pixels).

#[path = "trace_support/mod.rs"]
mod common;

use common::*;
use illum::image::{SAMPLE_COUNT_LAYER, SAMPLE_VARIANCE_LAYER};
use illum::trace::{GlobalRender, TraceOptions, render};

/// The reference's own noise per pixel (shared/refs/gi/README.md).
const REFERENCE_SIGMA: f64 = 0.0011;

fn render_cbox(spp: u32) -> GlobalRender {
    render_cbox_depth(spp, 65)
}

fn render_cbox_depth(spp: u32, max_depth: u32) -> GlobalRender {
    render_cbox_with(spp, |o| o.max_depth = max_depth)
}

fn render_cbox_with(spp: u32, set: impl FnOnce(&mut TraceOptions)) -> GlobalRender {
    let scene = cbox_scene(256);
    let mut opts = TraceOptions::from_scene(&scene);
    opts.spp = spp;
    set(&mut opts);
    render(&scene, &opts).expect("render")
}

#[test]
fn error_falls_at_least_as_fast_as_inverse_sqrt_spp_and_mean_agrees() {
    let reference = cbox_reference();
    let e4 = rmse(&render_cbox(4).rendered.color, &reference);
    let out = render_cbox(16);
    let e16 = rmse(&out.rendered.color, &reference);
    // Independent samples give a ratio of 2 (= √(16/4)); stratified samples do better. The 5 %
    // allows for the noise of the RMSE itself.
    assert!(
        e4 / e16 >= 2.0 * 0.95,
        "RMSE {e4} at 4 spp, {e16} at 16 spp"
    );
    let (m, r) = (mean_rgb(&out.rendered.color), mean_rgb(&reference));
    for c in 0..3 {
        assert!(
            (m[c] / r[c] - 1.0).abs() < 0.01,
            "mean {m} vs reference {r}"
        );
    }
    assert_eq!(out.stats.dropped_samples, 0);
}

/// Two-sided p-value of a standard normal deviate.
fn p_value(z: f64) -> f64 {
    // erfc via Abramowitz & Stegun 7.1.26 (|error| < 1.5e-7), enough for a threshold test.
    let x = z.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.327_591_1 * x);
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736
                + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    poly * (-x * x).exp()
}

/// Fraction of pixels whose three channels all pass the Šidák-corrected Z-test.
fn z_test_pass_fraction(out: &GlobalRender) -> f64 {
    let reference = cbox_reference();
    let img = &out.rendered.color;
    let var = out
        .rendered
        .layer(SAMPLE_VARIANCE_LAYER)
        .expect("variance layer");
    let samples = out
        .rendered
        .layer(SAMPLE_COUNT_LAYER)
        .expect("samples layer");
    let n = img.pixels.len();
    // Šidák correction of α = 0.01 over every pixel and channel tested.
    let alpha = 1.0 - (1.0 - 0.01f64).powf(1.0 / (3 * n) as f64);
    let mut pass = 0;
    for i in 0..n {
        let ok = (0..3).all(|c| {
            let d = (img.pixels[i][c] - reference.pixels[i][c]) as f64;
            let v =
                (var.data[3 * i + c] / samples.data[i]) as f64 + REFERENCE_SIGMA * REFERENCE_SIGMA;
            p_value(d / v.sqrt()) > alpha
        });
        pass += ok as usize;
    }
    pass as f64 / n as f64
}

#[test]
fn per_pixel_z_test_against_the_reference_passes() {
    let frac = z_test_pass_fraction(&render_cbox(32));
    assert!(frac >= 0.9975, "{:.3} % of pixels pass", 100.0 * frac);
}

/// Error-driven allocation (`distribute`) spends the same samples on average, still passes
/// the per-pixel test (each pixel against its own sample count), and lowers the error: most
/// of the error of a uniform render sits in a few hundred pixels on the light's edges.
#[test]
fn distributed_samples_stay_unbiased_and_lower_the_error() {
    let reference = cbox_reference();
    let uniform = rmse(&render_cbox(64).rendered.color, &reference);
    let out = render_cbox_with(64, |o| o.distribute = true);
    let distributed = rmse(&out.rendered.color, &reference);
    assert!(
        distributed < 0.88 * uniform,
        "RMSE {distributed} distributed against {uniform} uniform"
    );
    assert!(
        (out.stats.spp_mean - 64.0).abs() < 0.5,
        "{}",
        out.stats.spp_mean
    );
    assert!(out.stats.spp_min >= 32, "{}", out.stats.spp_min);
    assert_eq!(out.stats.spp_max, 512);
    let frac = z_test_pass_fraction(&out);
    assert!(frac >= 0.9975, "{:.3} % of pixels pass", 100.0 * frac);
}

#[test]
fn per_pixel_z_test_rejects_a_biased_render() {
    // Control: paths cut at two bounces (max_depth 3) miss about 10 % of the light; the test
    // must notice.
    let frac = z_test_pass_fraction(&render_cbox_depth(32, 3));
    assert!(
        frac < 0.9,
        "{:.3} % of pixels pass a biased render",
        100.0 * frac
    );
}

/// User + system CPU seconds of this process (Linux `/proc/self/stat`; 0 elsewhere).
fn process_cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    let fields: Vec<&str> = stat
        .rsplit(')')
        .next()
        .unwrap_or("")
        .split_whitespace()
        .collect();
    let tick = |i: usize| {
        fields
            .get(i)
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(0.0)
    };
    (tick(11) + tick(12)) / 100.0
}

/// The speed target: RMSE 0.0065 against the reference in less wall time than
/// Mitsuba 3's best (0.94 s, 64 spp, 2 threads). Heavy and timing-dependent, so ignored; run
/// `cargo test --release --test trace_cbox -- --ignored --nocapture`.
#[test]
#[ignore]
fn cbox_time_to_rmse() {
    let reference = cbox_reference();
    let runs = [16, 32, 48, 64, 96].map(|spp| (spp, false));
    for (spp, distribute) in runs.into_iter().chain([(45, true), (64, true)]) {
        let scene = cbox_scene(256);
        let mut opts = TraceOptions::from_scene(&scene);
        opts.spp = spp;
        opts.threads = Some(2);
        opts.distribute = distribute;
        let cpu0 = process_cpu_seconds();
        let out = render(&scene, &opts).expect("render");
        let cpu = process_cpu_seconds() - cpu0;
        let e = rmse(&out.rendered.color, &reference);
        // On a shared machine wall time is inflated by other load; CPU seconds / 2 estimates
        // the wall time on two otherwise idle cores.
        println!(
            "cbox-area 256x256 {spp:3} spp{}: RMSE {e:.5} in {:.3} s wall, {cpu:.2} CPU-s \
             ({:.1} Mrays/s wall, {:.1} Mrays per CPU-s, BVH {:?})",
            if distribute { " distributed" } else { "" },
            out.stats.time.as_secs_f64(),
            out.stats.rays_per_s / 1e6,
            out.stats.rays as f64 / cpu / 1e6,
            out.stats.build_time
        );
    }
}

/// Eight paths in SIMD lanes (the default here: Lambertian walls, an emissive quad) render the
/// image that one path at a time renders, to rounding: the lanes draw the same random numbers
/// and do the same arithmetic.
#[test]
fn lanes_render_the_image_of_single_paths() {
    let scene = cbox_scene(48);
    let mut opts = TraceOptions::from_scene(&scene);
    opts.spp = 16;
    let lanes = render(&scene, &opts).expect("render in lanes");
    opts.lanes = false;
    let single = render(&scene, &opts).expect("render path by path");
    let (a, b) = (&lanes.rendered.color.pixels, &single.rendered.color.pixels);
    let differ = a
        .iter()
        .zip(b)
        .filter(|(x, y)| (**x - **y).abs().max_element() > 1e-4 * (1.0 + y.abs().max_element()))
        .count();
    assert!(
        differ * 1000 <= a.len(),
        "{differ} of {} pixels differ",
        a.len()
    );
    assert_eq!(lanes.stats.rays, single.stats.rays);
    assert!(!single.stats.lanes);
    // CI's and every x86-64 machine since 2013 have AVX2; elsewhere both renders are single.
    #[cfg(target_arch = "x86_64")]
    assert_eq!(
        lanes.stats.lanes,
        std::arch::is_x86_feature_detected!("avx2")
    );
}
