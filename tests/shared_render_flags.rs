//! The render options that `render`, `compare`, `check` and `bench` share (one clap definition,
//! src/cli/render_flags.rs) are taken by each of them: a flag given changes what the command
//! writes, and every command lists it in its help under the same heading.

#[path = "cli_support/mod.rs"]
mod cli_support;

use std::path::Path;

use cli_support::{illum, scene, stderr, stdout};

fn ok(args: &[&str], dir: &Path) {
    let o = illum(args, dir);
    assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
}

#[test]
fn every_command_lists_the_shared_options_in_its_help() {
    let dir = tempfile::tempdir().unwrap();
    let shared = [
        (
            "render",
            &[
                "--seed",
                "--msaa",
                "--distribute",
                "--shading",
                "--spp",
                "--max-depth",
                "--exposure",
                "--encoding",
                "--tonemap",
                "--set",
            ][..],
        ),
        (
            "compare",
            &[
                "--seed",
                "--msaa",
                "--distribute",
                "--shading",
                "--spp",
                "--max-depth",
                "--exposure",
                "--encoding",
                "--tonemap",
                "--set",
            ],
        ),
        (
            "check",
            &[
                "--seed",
                "--msaa",
                "--distribute",
                "--shading",
                "--spp",
                "--max-depth",
                "--set",
            ],
        ),
        (
            "bench",
            &[
                "--seed",
                "--msaa",
                "--shading",
                "--max-depth",
                "--threads",
                "--set",
            ],
        ),
    ];
    for (sub, flags) in shared {
        let o = illum(&[sub, "--help"], dir.path());
        let help = stdout(&o);
        for flag in flags {
            assert!(
                help.contains(&format!("{flag} ")) || help.contains(&format!("{flag}\n")),
                "`{sub} --help` lacks {flag}"
            );
        }
        assert!(help.contains("Global (path tracer):"), "{sub}: {help}");
        assert!(help.contains("Local (Vulkan):"), "{sub}: {help}");
    }
}

#[test]
fn compare_takes_the_seed() {
    let dir = tempfile::tempdir().unwrap();
    let cbox = scene("cbox-point.toml");
    let run = |seed: &str, out: &str| {
        ok(
            &[
                "compare",
                &cbox,
                "-o",
                out,
                "--width",
                "16",
                "--height",
                "16",
                "--spp",
                "2",
                "--seed",
                seed,
                "--no-progress",
            ],
            dir.path(),
        );
        std::fs::read(dir.path().join(out).join("summary.json")).unwrap()
    };
    let a = run("0", "a");
    let b = run("1", "b");
    let c = run("0", "c");
    let metrics = |bytes: &[u8]| {
        let v: serde_json::Value = serde_json::from_slice(bytes).unwrap();
        v["local_vs_global"]["rmse"]["all"].as_f64().unwrap()
    };
    assert_eq!(
        metrics(&a),
        metrics(&c),
        "the same seed gives the same image"
    );
    assert_ne!(
        metrics(&a),
        metrics(&b),
        "--seed 1 gives other samples than --seed 0"
    );
}

#[test]
fn check_takes_the_shading_and_the_seed() {
    let dir = tempfile::tempdir().unwrap();
    let spot = scene("spotlight.toml");
    // Bless a Gouraud reference, then check a Phong render against it exactly.
    ok(
        &[
            "check",
            &spot,
            "--reference",
            "ref.png",
            "--width",
            "32",
            "--height",
            "32",
            "--update",
        ],
        dir.path(),
    );
    ok(
        &["check", &spot, "--reference", "ref.png", "--threshold", "0"],
        dir.path(),
    );
    let o = illum(
        &[
            "check",
            &spot,
            "--reference",
            "ref.png",
            "--threshold",
            "0",
            "--shading",
            "phong",
        ],
        dir.path(),
    );
    assert_eq!(
        o.status.code(),
        Some(1),
        "--shading phong must render otherwise: {}",
        stdout(&o)
    );
    // The path tracer's seed, the same way.
    let cbox = scene("cbox-area.toml");
    ok(
        &[
            "check",
            &cbox,
            "--mode",
            "global",
            "--reference",
            "g.exr",
            "--width",
            "16",
            "--height",
            "16",
            "--spp",
            "2",
            "--update",
        ],
        dir.path(),
    );
    ok(
        &[
            "check",
            &cbox,
            "--mode",
            "global",
            "--reference",
            "g.exr",
            "--spp",
            "2",
            "--threshold",
            "0",
            "--metric",
            "rmse",
        ],
        dir.path(),
    );
    let o = illum(
        &[
            "check",
            &cbox,
            "--mode",
            "global",
            "--reference",
            "g.exr",
            "--spp",
            "2",
            "--threshold",
            "0",
            "--metric",
            "rmse",
            "--seed",
            "3",
        ],
        dir.path(),
    );
    assert_eq!(
        o.status.code(),
        Some(1),
        "--seed 3 must give other samples: {}",
        stdout(&o)
    );
}

#[test]
fn bench_takes_the_shading_and_the_seed() {
    let dir = tempfile::tempdir().unwrap();
    let spot = scene("spotlight.toml");
    let run = |out: &str, extra: &[&str]| {
        let mut args = vec![
            "bench",
            spot.as_str(),
            "-o",
            out,
            "--width",
            "16",
            "--height",
            "16",
            "--max-spp",
            "2",
            "--reference-spp",
            "4",
            "--tessellation",
            "1",
        ];
        args.extend_from_slice(extra);
        ok(&args, dir.path());
        std::fs::read_to_string(dir.path().join(out).join("bench.csv")).unwrap()
    };
    let phong = run("phong", &["--shading", "phong"]);
    let shadings: Vec<&str> = phong
        .lines()
        .skip(1)
        .filter(|l| l.starts_with("local"))
        .map(|l| l.split(',').nth(1).unwrap())
        .collect();
    assert!(!shadings.is_empty(), "{phong}");
    assert!(
        shadings.iter().all(|s| *s == "phong"),
        "--shading phong benchmarks Phong alone: {phong}"
    );
    let global = |csv: &str| -> Vec<String> {
        csv.lines()
            .filter(|l| l.starts_with("path"))
            .map(|l| l.split(',').skip(5).take(2).collect::<Vec<_>>().join(","))
            .collect()
    };
    let seed0 = run("s0", &["--no-local"]);
    let seed5 = run("s5", &["--no-local", "--seed", "5"]);
    assert!(!global(&seed0).is_empty(), "{seed0}");
    assert_ne!(
        global(&seed0),
        global(&seed5),
        "--seed 5 gives other errors:\n{seed0}\n{seed5}"
    );
}

/// `render` and `check` have different `--mode` defaults, and both helps say why.
#[test]
fn render_and_check_explain_their_mode_defaults() {
    let dir = tempfile::tempdir().unwrap();
    let help = |sub: &str| {
        let o = illum(&[sub, "--help"], dir.path());
        stdout(&o).split_whitespace().collect::<Vec<_>>().join(" ")
    };
    let render = help("render");
    assert!(render.contains("[default: both]"), "{render}");
    assert!(render.contains("`illum check` compares one image with one reference, so its --mode is local or global, local by default"), "{render}");
    let check = help("check");
    assert!(check.contains("[default: local]"), "{check}");
    assert!(
        check.contains("no `both` here (`illum render`'s default)"),
        "{check}"
    );
}
