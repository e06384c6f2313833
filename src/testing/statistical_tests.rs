//! Tests of the statistical image test on synthetic Gaussian renders with a fixed seed.

use super::*;
use crate::testing::Artifacts;

/// SplitMix64 uniform numbers and Box–Muller normals: deterministic, no dependency.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        // (0, 1]: never 0, so ln is finite.
        (((z ^ (z >> 31)) >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }

    fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

const W: u32 = 48;
const H: u32 = 40;
/// Per-sample standard deviation relative to the mean: a noisy render.
const NOISE: f64 = 0.1;

/// True per-pixel mean: a colour gradient, with a black (zero-variance) first column.
fn truth(x: u32, y: u32, c: usize) -> f64 {
    if x == 0 {
        return 0.0;
    }
    0.2 + 0.6 * x as f64 / W as f64 + 0.1 * c as f64 + 0.05 * y as f64 / H as f64
}

/// A render of `n` samples per pixel: each channel's samples are N(bias · μ, (NOISE · μ)²);
/// returns the sample mean and the unbiased sample variance as layers.
fn render(seed: u64, n: usize, bias: f64) -> Rendered {
    let mut rng = Rng(seed);
    let mut color = Image::new(W, H, Vec4::ONE);
    let mut variance = Vec::new();
    for y in 0..H {
        for x in 0..W {
            let mut mean = [0.0f32; 3];
            let mut var = [0.0f32; 3];
            for c in 0..3 {
                let mu = truth(x, y, c) * bias;
                let sigma = NOISE * truth(x, y, c);
                let samples: Vec<f64> = (0..n).map(|_| mu + sigma * rng.normal()).collect();
                let m = samples.iter().sum::<f64>() / n as f64;
                let v = samples.iter().map(|s| (s - m).powi(2)).sum::<f64>() / (n - 1) as f64;
                mean[c] = m as f32;
                var[c] = v as f32;
            }
            color.set(x, y, Vec4::new(mean[0], mean[1], mean[2], 1.0));
            variance.push(Vec3::from_array(var));
        }
    }
    let samples = vec![n as f32; variance.len()];
    Rendered {
        color,
        layers: statistics_layers(&variance, &samples).to_vec(),
    }
}

/// A converged reference: mean drawn from N(μ, σ²/n) directly, variance the true σ².
fn reference(dir: &Path, n: usize) -> PathBuf {
    let mut rng = Rng(7);
    let mut color = Image::new(W, H, Vec4::ONE);
    let mut variance = Vec::new();
    for y in 0..H {
        for x in 0..W {
            let sigma = |c| NOISE * truth(x, y, c);
            let m = |c, rng: &mut Rng| truth(x, y, c) + sigma(c) / (n as f64).sqrt() * rng.normal();
            let mean = [m(0, &mut rng), m(1, &mut rng), m(2, &mut rng)];
            color.set(
                x,
                y,
                Vec4::new(mean[0] as f32, mean[1] as f32, mean[2] as f32, 1.0),
            );
            variance.push(Vec3::new(sigma(0) as f32, sigma(1) as f32, sigma(2) as f32).powf(2.0));
        }
    }
    let path = dir.join("reference.exr");
    let layers = statistics_layers(&variance, &vec![n as f32; variance.len()]);
    write_exr(&color, &layers, &path, &ExrOptions::default()).unwrap();
    path
}

fn options() -> StatisticalOptions {
    StatisticalOptions {
        update: false,
        ..StatisticalOptions::default()
    }
}

#[test]
fn accepts_noisy_renders_from_the_same_distribution() {
    let dir = tempfile::tempdir().unwrap();
    let reference = reference(dir.path(), 4096);
    for seed in [1, 2, 3] {
        let outcome = check_statistical(render(seed, 256, 1.0), &reference, &options()).unwrap();
        assert!(outcome.passed, "{outcome}");
        assert!(outcome.actual_path.is_none(), "no pictures on success");
    }
    // The same renders with the planted bias fail (see the next test): the pass is not blind.
}

#[test]
fn rejects_a_planted_two_percent_bias_and_writes_pictures() {
    let dir = tempfile::tempdir().unwrap();
    let reference = reference(dir.path(), 4096);
    let outcome = check_statistical(render(1, 256, 1.02), &reference, &options()).unwrap();
    assert!(!outcome.passed, "{outcome}");
    assert!(outcome.accepted < 0.95, "{outcome}");
    assert_eq!(
        outcome.actual_path,
        Some(dir.path().join("reference-actual.png"))
    );
    assert!(dir.path().join("reference-difference.png").exists());
    if update_requested() {
        return; // the assert form would bless instead of failing
    }
    let biased = render(1, 256, 1.02);
    let panic = std::panic::catch_unwind(|| {
        assert_statistically_matches(&biased, &reference, &StatisticalOptions::default())
    })
    .expect_err("the assert form panics on a mismatch");
    let message = panic.downcast_ref::<String>().expect("a formatted message");
    assert!(
        message.starts_with("statistical image test failed: reference: FAILED")
            && message.contains("% of pixels accept"),
        "{message}"
    );
}

#[test]
fn without_a_variance_layer_the_reference_variance_is_used() {
    let dir = tempfile::tempdir().unwrap();
    let reference = reference(dir.path(), 4096);
    let strip = |r: Rendered| Rendered {
        color: r.color,
        layers: Vec::new(),
    };
    let opts = StatisticalOptions {
        samples: Some(256.0),
        ..options()
    };
    assert!(
        check_statistical(strip(render(4, 256, 1.0)), &reference, &opts)
            .unwrap()
            .passed
    );
    assert!(
        !check_statistical(strip(render(4, 256, 1.02)), &reference, &opts)
            .unwrap()
            .passed
    );
    // Without a sample count there is nothing to test with.
    let err = check_statistical(strip(render(4, 16, 1.0)), &reference, &options()).unwrap_err();
    assert!(err.to_string().contains("no `samples` layer"), "{err}");
}

#[test]
fn zero_variance_pixels_accept_only_equal_means() {
    assert_eq!(welch_p(0.0, 0.0, 16.0, 0.0, 0.0, 1024.0), 1.0);
    assert_eq!(welch_p(17.0, 0.0, 16.0, 17.000_01, 0.0, 1024.0), 1.0);
    assert_eq!(welch_p(17.0, 0.0, 16.0, 17.1, 0.0, 1024.0), 0.0);
    assert_eq!(welch_p(f64::NAN, 1.0, 16.0, 0.0, 1.0, 16.0), 0.0);
}

#[test]
fn welch_reduces_to_the_pooled_t_test_for_equal_groups() {
    // Equal n and variance: t = d / sqrt(2 s² / n), ν = 2 (n − 1).
    let (d, s2, n): (f64, f64, f64) = (0.3, 0.5, 10.0);
    let t = d / (2.0 * s2 / n).sqrt();
    let expected = two_sided_p(t, 2.0 * (n - 1.0));
    assert!((welch_p(d, s2, n, 0.0, s2, n) - expected).abs() < 1e-14);
    assert!(
        (welch_p(0.0, s2, n, d, s2, n) - expected).abs() < 1e-14,
        "symmetric"
    );
}

#[test]
fn blessing_writes_layers_and_the_render_then_matches_itself() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("blessed.exr");
    let r = render(9, 64, 1.0);
    let bless = StatisticalOptions {
        update: true,
        ..options()
    };
    assert!(check_statistical(&r, &path, &bless).unwrap().updated);
    let back = read_exr(&path).unwrap();
    let names: Vec<_> = back.layers.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(names, [SAMPLE_COUNT_LAYER, SAMPLE_VARIANCE_LAYER]);
    let outcome = check_statistical(&r, &path, &options()).unwrap();
    assert!(outcome.passed && outcome.rejected_pixels == 0, "{outcome}");
}

#[test]
fn unusable_references_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("ref.png");
    let err = check_statistical(render(1, 4, 1.0), &png, &options()).unwrap_err();
    assert!(err.to_string().contains("must be an EXR"), "{err}");

    let plain = dir.path().join("plain.exr");
    let layers = [statistics_layers(&[], &vec![64.0; (W * H) as usize])[1].clone()];
    write_exr(
        &Image::new(W, H, Vec4::ONE),
        &layers,
        &plain,
        &ExrOptions::default(),
    )
    .unwrap();
    let err = check_statistical(render(1, 4, 1.0), &plain, &options()).unwrap_err();
    assert!(
        err.to_string().contains("plain.exr: no `variance` layer"),
        "{err}"
    );

    let err = check_statistical(render(1, 1, 1.0), &plain, &options()).unwrap_err();
    assert!(err.to_string().contains("at least 2 samples"), "{err}");

    let bless = StatisticalOptions {
        update: true,
        samples: Some(64.0),
        ..options()
    };
    let bare = Rendered {
        color: Image::new(W, H, Vec4::ONE),
        layers: Vec::new(),
    };
    let err = check_statistical(&bare, dir.path().join("new.exr"), &bless).unwrap_err();
    assert!(
        err.to_string().contains("no `variance` layer to bless"),
        "{err}"
    );
    assert!(!dir.path().join("new.exr").exists());

    let opts = StatisticalOptions {
        alpha: 1.5,
        artifacts: Artifacts::Never,
        ..options()
    };
    assert!(check_statistical(render(1, 4, 1.0), &plain, &opts).is_err());
}

#[test]
fn exact_reference_without_layers_runs_a_one_sample_test() {
    let dir = tempfile::tempdir().unwrap();
    let mut truth_image = Image::new(W, H, Vec4::ONE);
    for y in 0..H {
        for x in 0..W {
            let t = |c| truth(x, y, c) as f32;
            truth_image.set(x, y, Vec4::new(t(0), t(1), t(2), 1.0));
        }
    }
    let path = dir.path().join("exact.exr");
    write_exr(&truth_image, &[], &path, &ExrOptions::default()).unwrap();
    let exact = StatisticalOptions {
        reference_exact: true,
        ..options()
    };
    assert!(
        check_statistical(render(5, 256, 1.0), &path, &exact)
            .unwrap()
            .passed
    );
    assert!(
        !check_statistical(render(5, 256, 1.02), &path, &exact)
            .unwrap()
            .passed
    );
    // Without the flag the plain EXR is not a statistical reference.
    let err = check_statistical(render(5, 256, 1.0), &path, &options()).unwrap_err();
    assert!(err.to_string().contains("no `samples` layer"), "{err}");
    // And the render must bring its own variance.
    let bare = Rendered {
        color: truth_image.clone(),
        layers: Vec::new(),
    };
    let exact_with_n = StatisticalOptions {
        samples: Some(64.0),
        ..exact
    };
    let err = check_statistical(&bare, &path, &exact_with_n).unwrap_err();
    assert!(err.to_string().contains("taken as exact"), "{err}");
}
