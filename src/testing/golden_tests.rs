//! Tests of the deterministic golden-image check.

use super::*;

/// A small scene-like picture: a lit gradient disc on a dark background.
fn picture() -> Image {
    let mut img = Image::new(32, 24, Vec4::new(0.05, 0.05, 0.08, 1.0));
    for y in 0..24 {
        for x in 0..32 {
            let (dx, dy) = (x as f32 - 16.0, y as f32 - 12.0);
            if dx * dx + dy * dy < 81.0 {
                let shade = 0.3 + 0.05 * (9.0 - dy);
                img.set(x, y, Vec4::new(shade, shade * 0.8, 0.2, 1.0));
            }
        }
    }
    img
}

fn options(metric: Metric, threshold: f64) -> CheckOptions {
    CheckOptions {
        update: false,
        ..CheckOptions::new(metric, threshold)
    }
}

fn files(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn blessed_reference_matches_itself_with_every_metric_and_format() {
    let dir = tempfile::tempdir().unwrap();
    let img = picture();
    for file in ["golden.png", "golden.exr"] {
        let reference = dir.path().join(file);
        let bless = CheckOptions {
            update: true,
            ..options(Metric::Rmse, 0.0)
        };
        assert!(check_render(&img, &reference, &bless).unwrap().updated);
        for metric in [
            Metric::FlipMean,
            Metric::FlipP99,
            Metric::Rmse,
            Metric::RelMse,
        ] {
            let c = check_render(&img, &reference, &options(metric, 0.0)).unwrap();
            assert!(c.passed && c.value == 0.0, "{file} {metric}: {c}");
        }
    }
    assert_eq!(
        files(dir.path()),
        ["golden.exr", "golden.png"],
        "no pictures on success"
    );
}

#[test]
fn planted_change_fails_and_writes_both_pictures_beside_the_reference() {
    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("disc.png");
    let bless = CheckOptions {
        update: true,
        ..options(Metric::FlipMean, 0.01)
    };
    check_render(picture(), &reference, &bless).unwrap();

    // The planted bug: a 4x4 block of the disc lit green.
    let mut changed = picture();
    for y in 10..14 {
        for x in 14..18 {
            changed.set(x, y, Vec4::new(0.0, 1.0, 0.0, 1.0));
        }
    }
    // Without the change the same check passes.
    let opts = options(Metric::FlipMean, 0.01);
    assert!(check_render(picture(), &reference, &opts).unwrap().passed);

    let c = check_render(&changed, &reference, &opts).unwrap();
    assert!(!c.passed && c.value > 0.01, "{c}");
    assert_eq!(c.actual_path, Some(dir.path().join("disc-actual.png")));
    assert_eq!(
        c.difference_path,
        Some(dir.path().join("disc-difference.png"))
    );
    let actual =
        crate::image::read_png(dir.path().join("disc-actual.png"), Default::default()).unwrap();
    assert_eq!(
        actual.get(15, 11).y,
        1.0,
        "the actual picture is the render"
    );
    let diff =
        crate::image::read_png(dir.path().join("disc-difference.png"), Default::default()).unwrap();
    assert!(
        diff.get(15, 11).x > diff.get(2, 2).x,
        "the heat map shows where"
    );
    let msg = c.to_string();
    assert!(
        msg.contains("FAILED") && msg.contains("disc-difference.png"),
        "{msg}"
    );

    for metric in [Metric::FlipP99, Metric::Rmse, Metric::RelMse] {
        assert!(
            !check_render(&changed, &reference, &options(metric, 0.01))
                .unwrap()
                .passed
        );
    }
}

#[test]
fn assert_form_panics_with_the_outcome_and_honours_output_dir() {
    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("ref.exr");
    let bless = CheckOptions {
        update: true,
        ..options(Metric::Rmse, 0.0)
    };
    check_render(picture(), &reference, &bless).unwrap();
    let mut brighter = picture();
    for p in &mut brighter.pixels {
        *p *= 1.1;
    }
    let out = dir.path().join("failures");
    let opts = CheckOptions {
        output_dir: Some(out.clone()),
        ..options(Metric::Rmse, 1e-3)
    };
    let c = check_render(&brighter, &reference, &opts).unwrap();
    assert!(!c.passed);
    assert_eq!(files(&out), ["ref-actual.png", "ref-difference.png"]);
    // RMSE of a 10 % brighter picture, computed here by hand.
    let n = picture().pixels.len() as f64;
    let expected = (picture()
        .pixels
        .iter()
        .map(|p| (0..3).map(|c| (p[c] as f64 * 0.1).powi(2)).sum::<f64>())
        .sum::<f64>()
        / (3.0 * n))
        .sqrt();
    assert!(
        (c.value - expected).abs() < 1e-6 * expected,
        "{} vs {expected}",
        c.value
    );

    if update_requested() {
        return; // the assert form would bless instead of failing
    }
    let rmse = |threshold| CheckOptions::new(Metric::Rmse, threshold);
    let panic = std::panic::catch_unwind(|| {
        assert_render_matches(&brighter, &reference, &rmse(1e-3));
    })
    .expect_err("the assert form panics on a mismatch");
    let message = panic.downcast_ref::<String>().expect("a formatted message");
    assert!(
        message.starts_with("image test failed: ")
            && message.contains("rmse")
            && message.contains("exceeds threshold 0.001")
            && message.contains("-difference.png"),
        "{message}"
    );
    assert!(assert_render_matches(picture(), &reference, &rmse(1e-6)).passed);
    let missing = std::panic::catch_unwind(|| {
        assert_render_matches(picture(), reference.with_file_name("none.png"), &rmse(1e-6));
    })
    .expect_err("a missing reference panics");
    let message = missing
        .downcast_ref::<String>()
        .expect("a formatted message");
    assert!(
        message.contains("could not run") && message.contains("none.png"),
        "{message}"
    );
}

#[test]
fn always_writes_pictures_when_asked() {
    let dir = tempfile::tempdir().unwrap();
    // Blessing creates a new reference folder.
    let reference = dir.path().join("golden/a.png");
    let bless = CheckOptions {
        update: true,
        ..options(Metric::Rmse, 0.0)
    };
    check_render(picture(), &reference, &bless).unwrap();
    let folder = dir.path().join("golden");
    let opts = CheckOptions {
        artifacts: Artifacts::Always,
        ..options(Metric::Rmse, 0.0)
    };
    let c = check_render(picture(), &reference, &opts).unwrap();
    assert!(c.passed && c.actual_path.is_some());
    assert_eq!(
        files(&folder),
        ["a-actual.png", "a-difference.png", "a.png"]
    );
}

#[test]
fn missing_reference_and_bad_settings_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nothing.png");
    let err = check_render(picture(), &missing, &options(Metric::Rmse, 0.1)).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("nothing.png") && msg.contains("ILLUM_UPDATE_REFERENCES=1"),
        "{msg}"
    );
    let err = check_render(picture(), &missing, &options(Metric::Rmse, f64::NAN)).unwrap_err();
    assert!(err.to_string().contains("threshold"));
    let err = check_render(
        picture(),
        dir.path().join("r.tif"),
        &options(Metric::Rmse, 0.1),
    )
    .unwrap_err();
    assert!(err.to_string().contains("unsupported file extension"));

    let small = dir.path().join("small.png");
    let bless = CheckOptions {
        update: true,
        ..options(Metric::Rmse, 0.1)
    };
    check_render(Image::new(8, 8, Vec4::ONE), &small, &bless).unwrap();
    let msg = check_render(picture(), &small, &options(Metric::Rmse, 0.1))
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("small.png") && msg.contains("sizes differ"),
        "{msg}"
    );
}

#[test]
fn metric_names_parse() {
    for m in [
        Metric::FlipMean,
        Metric::FlipP99,
        Metric::Rmse,
        Metric::RelMse,
    ] {
        assert_eq!(m.to_string().parse::<Metric>(), Ok(m));
    }
    assert!("psnr".parse::<Metric>().unwrap_err().contains("flip-mean"));
}
