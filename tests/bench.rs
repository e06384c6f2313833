//! `illum bench` end to end on a tiny render: rows for every method, the fitted ambient never
//! worse than the scene's own, the reference cached and reused, CSV and charts written.

use std::path::Path;
use std::process::Command;

use illum::benchmark::{self, BenchOptions, CSV_HEADER, Method};
use illum::scene::{Shading, load_scene};

const SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/default.toml");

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
            eprintln!("skipping the local part: no Vulkan here ({e})");
            false
        }
    }
}

#[test]
fn library_run_measures_every_method_and_caches_the_reference() {
    let dir = tempfile::tempdir().unwrap();
    let mut scene = load_scene(Path::new(SCENE)).unwrap();
    scene.settings.width = 32;
    scene.settings.height = 32;
    let local = vulkan();
    let options = BenchOptions {
        max_spp: 4,
        time_budget: None,
        reference_spp: 16,
        tessellation: vec![0.5, 1.0],
        local,
        local_repeats: 1,
        ..BenchOptions::default()
    };
    let report = benchmark::run(&scene, Path::new(SCENE), dir.path(), &options).unwrap();
    assert!(report.reference_rendered && report.reference.exists());
    let spp: Vec<u32> = report.rows.iter().filter_map(|r| r.spp).collect();
    assert_eq!(spp, [1, 2, 4]);
    let pt: Vec<f64> = report
        .rows
        .iter()
        .filter(|r| r.method == Method::PathTracer)
        .map(|r| r.errors.rmse)
        .collect();
    assert!(pt[2] < pt[0], "more samples, less error: {pt:?}");

    if local {
        for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
            for t in [0.5, 1.0] {
                let find = |m: Method| {
                    report
                        .rows
                        .iter()
                        .find(|r| {
                            r.method == m && r.shading == Some(shading) && r.tessellation == Some(t)
                        })
                        .unwrap_or_else(|| panic!("{m:?} {shading:?} x{t} missing"))
                };
                let (plain, fitted) = (find(Method::Local), find(Method::LocalFittedAmbient));
                // The fit minimises the squared error over all ambients, the scene's included.
                assert!(
                    fitted.errors.rmse <= plain.errors.rmse * (1.0 + 1e-4) + 1e-6,
                    "{shading:?} x{t}: fitted {} > scene's {}",
                    fitted.errors.rmse,
                    plain.errors.rmse
                );
                assert!(fitted.ambient.is_some() && plain.ambient.is_none());
            }
        }
        let coarse = report
            .rows
            .iter()
            .find(|r| r.tessellation == Some(0.5))
            .unwrap();
        let fine = report
            .rows
            .iter()
            .find(|r| r.tessellation == Some(1.0))
            .unwrap();
        assert!(
            coarse.triangles * 3 < fine.triangles,
            "half the edges, a quarter the triangles"
        );
        assert!(dir.path().join("local-phong-fitted.png").exists());
    }

    let files = benchmark::write_report(&report, dir.path()).unwrap();
    assert_eq!(files.len(), 3);
    let csv = std::fs::read_to_string(dir.path().join("bench.csv")).unwrap();
    assert_eq!(csv.lines().next(), Some(CSV_HEADER));
    assert_eq!(csv.lines().count(), report.rows.len() + 1);
    assert!(dir.path().join("bench.png").exists() && dir.path().join("bench.svg").exists());

    // A second run finds the cached reference.
    let again = BenchOptions {
        max_spp: 1,
        local: false,
        ..options
    };
    let second = benchmark::run(&scene, Path::new(SCENE), dir.path(), &again).unwrap();
    assert!(!second.reference_rendered);
    assert_eq!(second.reference, report.reference);
    assert_eq!(
        second.rows[0].errors, report.rows[0].errors,
        "same seed, same reference"
    );
}

#[test]
fn cli_writes_csv_and_charts() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("b");
    let o = Command::new(env!("CARGO_BIN_EXE_illum"))
        .args(["-q", "bench", SCENE, "-o", out.to_str().unwrap()])
        .args([
            "--width",
            "16",
            "--height",
            "16",
            "--max-spp",
            "2",
            "--reference-spp",
            "8",
        ])
        .args(["--no-local"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["bench.csv", "bench.png", "bench.svg", "reference.png"] {
        assert!(out.join(f).exists(), "{f}");
    }
    let bad = Command::new(env!("CARGO_BIN_EXE_illum"))
        .args([
            "bench",
            SCENE,
            "--max-spp",
            "0",
            "-o",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    // A bad option value is a usage error: exit 2 with clap's usage line.
    assert_eq!(bad.status.code(), Some(2), "max-spp 0 is refused");
    let stderr = String::from_utf8_lossy(&bad.stderr);
    assert!(
        stderr.contains("--max-spp") && stderr.contains("Usage:"),
        "{stderr}"
    );
}

/// The energy-scaling note is an info line: absent at the default level (it was a warning on
/// every render of the built-in scene), and at -v once per material per process, however many
/// renders `bench` makes (reference plus one per spp).
#[test]
fn energy_note_is_info_and_not_repeated_per_render() {
    let dir = tempfile::tempdir().unwrap();
    let bench = |verbose: bool| {
        let out = dir.path().join(if verbose { "v" } else { "q" });
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_illum"));
        if verbose {
            cmd.arg("-v");
        }
        let o = cmd
            .args(["bench", "scenes/default.toml", "-o", out.to_str().unwrap()])
            .args(["--width", "8", "--height", "8", "--max-spp", "4"])
            .args(["--reference-spp", "8", "--no-local"])
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .env_remove("RUST_LOG")
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert!(o.status.success(), "{err}");
        err
    };
    let quiet = bench(false);
    assert!(!quiet.contains("exceeds 1"), "{quiet}");
    let err = bench(true);
    let notes: Vec<&str> = err.lines().filter(|l| l.contains("exceeds 1")).collect();
    assert!(
        notes
            .iter()
            .any(|l| l.contains("INFO") && l.contains("'brass'")),
        "brass should be scaled: {err}"
    );
    let mut distinct = notes.clone();
    distinct.sort();
    distinct.dedup();
    assert_eq!(notes.len(), distinct.len(), "{err}");
}
