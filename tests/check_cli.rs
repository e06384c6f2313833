//! `illum check` as a user runs it: exit codes (0 match, 1 mismatch or error, 2 usage) and the
//! pictures it always writes. (The examples of its `--help` run in tests/help_examples.rs.)

use std::path::Path;
use std::process::{Command, Output};

fn illum(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_illum"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the illum binary runs")
}

fn text(o: &Output) -> String {
    format!(
        "stdout: {}\nstderr: {}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Whether Vulkan works here; under CI it must.
fn vulkan() -> bool {
    match illum::raster::Renderer::new(&illum::raster::RasterOptions {
        validation: false,
        ..Default::default()
    }) {
        Ok(_) => true,
        Err(e) if std::env::var_os("CI").is_some() => {
            panic!("CI is set and Vulkan is unavailable: {e}")
        }
        Err(e) => {
            eprintln!("skipping: no Vulkan here ({e})");
            false
        }
    }
}

const SIZE: [&str; 4] = ["--width", "48", "--height", "48"];

#[test]
fn local_check_blesses_passes_and_fails_a_planted_change() {
    if !vulkan() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("refs/spot.png");
    let out = dir.path().join("out");
    let (reference_s, out_s) = (reference.to_str().unwrap(), out.to_str().unwrap());
    let run = |scene: &str, extra: &[&str]| {
        let mut args = vec!["check", scene, "--reference", reference_s, "-o", out_s];
        args.extend_from_slice(&SIZE);
        args.extend_from_slice(extra);
        illum(&args)
    };

    let blessed = run("scenes/spotlight.toml", &["--update"]);
    assert_eq!(blessed.status.code(), Some(0), "{}", text(&blessed));
    assert!(
        reference.exists(),
        "--update writes the reference (and its folder)"
    );
    for f in ["spot-actual.png", "spot-difference.png"] {
        assert!(out.join(f).exists(), "{f} is written on update too");
        std::fs::remove_file(out.join(f)).unwrap();
    }

    let same = run(
        "scenes/spotlight.toml",
        &["--metric", "rmse", "--threshold", "0"],
    );
    assert_eq!(same.status.code(), Some(0), "{}", text(&same));
    assert!(String::from_utf8_lossy(&same.stdout).contains("passed"));
    assert!(out.join("spot-actual.png").exists() && out.join("spot-difference.png").exists());

    // The spotlight 5 % dimmer (GL_LIGHT0's diffuse is white by default).
    let scene = std::fs::read_to_string("scenes/spotlight.toml").unwrap();
    let dimmer = scene.replace(
        "spot_exponent = 8.0",
        "spot_exponent = 8.0\ndiffuse = [0.95, 0.95, 0.95]",
    );
    assert_ne!(scene, dimmer);
    let planted = dir.path().join("dimmer.toml");
    std::fs::write(&planted, dimmer).unwrap();
    std::fs::remove_file(out.join("spot-actual.png")).unwrap();
    let failed = run(
        planted.to_str().unwrap(),
        &["--metric", "rmse", "--threshold", "0.002"],
    );
    assert_eq!(failed.status.code(), Some(1), "{}", text(&failed));
    assert!(String::from_utf8_lossy(&failed.stdout).contains("FAILED"));
    assert!(out.join("spot-actual.png").exists(), "pictures on failure");
}

#[test]
fn errors_exit_1_and_usage_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("none.png");
    let m = missing.to_str().unwrap();
    let o = illum(&[
        "check",
        "scenes/spotlight.toml",
        "--reference",
        m,
        "--width",
        "8",
        "--height",
        "8",
    ]);
    // Without Vulkan this fails before the comparison, also with exit 1.
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    if vulkan() {
        assert!(text(&o).contains("does not exist"), "{}", text(&o));
    }
    let o = illum(&[
        "check",
        "scenes/spotlight.toml",
        "--reference",
        m,
        "--metric",
        "psnr",
    ]);
    assert_eq!(o.status.code(), Some(2), "unknown metric: {}", text(&o));
    let o = illum(&["check", "scenes/spotlight.toml"]);
    assert_eq!(o.status.code(), Some(2), "no --reference: {}", text(&o));
    let o = illum(&[
        "check",
        "scenes/spotlight.toml",
        "--reference",
        m,
        "--statistical",
    ]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "statistical needs global: {}",
        text(&o)
    );
    let o = illum(&["check", "scenes/no-such-scene.toml", "--reference", m]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
}

#[test]
fn global_statistical_check_blesses_and_passes() {
    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("cbox.exr");
    let r = reference.to_str().unwrap();
    let common = [
        "check",
        "scenes/cbox-area.toml",
        "--mode",
        "global",
        "--statistical",
        "--reference",
        r,
        "--width",
        "24",
        "--height",
        "24",
    ];
    let bless: Vec<&str> = common
        .iter()
        .copied()
        .chain(["--spp", "64", "--seed", "1", "--update"])
        .collect();
    let o = illum(&bless);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(Path::new(r).exists());
    let test: Vec<&str> = common
        .iter()
        .copied()
        .chain(["--spp", "32", "--seed", "2"])
        .collect();
    let o = illum(&test);
    assert_eq!(
        o.status.code(),
        Some(0),
        "independent samples pass: {}",
        text(&o)
    );
    assert!(dir.path().join("cbox-actual.png").exists());
    assert!(dir.path().join("cbox-difference.png").exists());
}

/// Without --width/--height the render takes the reference's size; a size given that differs
/// from it is refused before rendering (the device named does not exist, so a render would
/// fail on that instead).
#[test]
fn the_size_comes_from_the_reference_and_a_mismatch_is_refused_first() {
    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("d.png");
    let (r, out) = (reference.to_str().unwrap(), dir.path().to_str().unwrap());
    let global = [
        "check",
        "scenes/default.toml",
        "--mode",
        "global",
        "--spp",
        "1",
        "--reference",
        r,
        "-o",
        out,
    ];
    let bless = illum(
        &[
            &global[..],
            &["--width", "24", "--height", "16", "--update"],
        ]
        .concat(),
    );
    assert_eq!(bless.status.code(), Some(0), "{}", text(&bless));
    assert_eq!(image::image_dimensions(&reference).unwrap(), (24, 16));
    let actual = dir.path().join("d-actual.png");
    std::fs::remove_file(&actual).unwrap();
    // The default scene is 512x512: without the reference's size this was a size error.
    let plain = illum(&global);
    assert_eq!(plain.status.code(), Some(0), "{}", text(&plain));
    assert_eq!(image::image_dimensions(&actual).unwrap(), (24, 16));
    std::fs::remove_file(&actual).unwrap();
    let other = illum(&[
        "check",
        "scenes/default.toml",
        "--reference",
        r,
        "-o",
        out,
        "--width",
        "32",
        "--device",
        "no such device",
    ]);
    assert_eq!(other.status.code(), Some(1), "{}", text(&other));
    let err = String::from_utf8_lossy(&other.stderr);
    assert!(err.contains("32x32") && err.contains("24x16"), "{err}");
    assert!(!actual.exists(), "nothing rendered");
    // A missing reference is an error (exit 1), and the render is still written to look at.
    let none = dir.path().join("none.png");
    let mut args = global;
    args[7] = none.to_str().unwrap();
    let missing = illum(&[&args[..], &["--width", "8", "--height", "8"]].concat());
    assert_eq!(missing.status.code(), Some(1), "{}", text(&missing));
    assert!(
        text(&missing).contains("does not exist"),
        "{}",
        text(&missing)
    );
    let written = dir.path().join("none-actual.png");
    assert_eq!(image::image_dimensions(&written).unwrap(), (8, 8));
    assert!(!none.exists(), "no reference is made without --update");
}
