//! `illum::compare` end to end on a small Cornell box (64x64, 8 spp): every file is written,
//! `summary.json` agrees with metrics recomputed from the written EXRs, the local parts add up,
//! and `report.html` loads in headless Chromium with every image decoded and no console error.
//!
//! Needs Vulkan (lavapipe) and, for the report test, Debian's `chromium`. Without them the
//! tests skip with a printed reason, except under `CI`, where they fail.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use glam::Vec4;
use illum::compare::{self, CompareOptions, Reference};
use illum::image::metrics::{self, Metrics, PerChannel};
use illum::image::{Image, Rendered, read_exr, read_png};
use illum::raster::{RasterOptions, Renderer};
use illum::scene::load_scene;
use illum::trace::TraceOptions;
use serde_json::Value;

const SIZE: u32 = 64;
const FILES: [&str; 14] = [
    "local.png",
    "local.exr",
    "global.png",
    "global.exr",
    "difference.png",
    "flip.png",
    "local-direct.png",
    "local-ambient.png",
    "global-direct.png",
    "global-indirect.png",
    "shadow-mask.png",
    "local-fitted.png",
    "summary.json",
    "report.html",
];

fn ci() -> bool {
    std::env::var_os("CI").is_some()
}

fn grey() -> Image {
    Image::new(SIZE, SIZE, Vec4::new(0.3, 0.25, 0.2, 1.0))
}

/// The comparison's output directory, made once for all tests; `None` without Vulkan.
fn output() -> Option<&'static Path> {
    static DIR: OnceLock<Option<tempfile::TempDir>> = OnceLock::new();
    DIR.get_or_init(|| {
        if let Err(e) = Renderer::new(&RasterOptions::default()) {
            assert!(!ci(), "CI is set and Vulkan is unavailable: {e}");
            eprintln!("skipping: no Vulkan here ({e})");
            return None;
        }
        let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
        let mut scene = load_scene(&root.join("scenes/cbox-point.toml")).unwrap();
        scene.settings.width = SIZE;
        scene.settings.height = SIZE;
        // Some ambient, so that the ambient part and the fit have something to show.
        scene.light_model.ambient = glam::Vec3::splat(0.1);
        let mut trace = TraceOptions::from_scene(&scene);
        trace.spp = 8;
        let opts = CompareOptions {
            raster: RasterOptions::default(),
            trace,
            reference: Some(Reference {
                name: "grey".into(),
                image: grey(),
            }),
        };
        let c = compare::compare(&scene, &opts).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let wrote = c.write(&out).unwrap();
        assert_eq!(wrote.len(), FILES.len());
        Some(dir)
    })
    .as_ref()
    .map(|d| {
        let p: &'static Path = Box::leak(d.path().join("out").into_boxed_path());
        p
    })
}

fn summary(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

fn close(json: &Value, want: f64, what: &str) {
    let got = json
        .as_f64()
        .unwrap_or_else(|| panic!("{what}: {json} is no number"));
    assert!(
        // f64 sums over f32 pixels: the order of summation may differ in the last digits.
        (got - want).abs() <= 1e-7 * want.abs().max(1.0),
        "{what}: summary {got}, recomputed {want}"
    );
}

fn close_channels(json: &Value, want: &PerChannel, what: &str) {
    for (k, v) in [
        ("r", want.r),
        ("g", want.g),
        ("b", want.b),
        ("all", want.all),
    ] {
        close(&json[k], v, &format!("{what}.{k}"));
    }
}

fn check_metrics(json: &Value, m: &Metrics, what: &str) {
    close_channels(&json["rmse"], &m.rmse, &format!("{what}.rmse"));
    close_channels(
        &json["relative_mse"],
        &m.relative_mse,
        &format!("{what}.relative_mse"),
    );
    close_channels(&json["psnr"], &m.psnr, &format!("{what}.psnr"));
    close_channels(&json["ssim"], &m.ssim, &format!("{what}.ssim"));
    close_channels(
        &json["mean_test"],
        &m.mean_test,
        &format!("{what}.mean_test"),
    );
    close_channels(
        &json["mean_reference"],
        &m.mean_reference,
        &format!("{what}.mean_reference"),
    );
    for (k, v) in [
        ("flip_mean", m.flip_mean),
        ("flip_p50", m.flip_p50),
        ("flip_p90", m.flip_p90),
        ("flip_p99", m.flip_p99),
    ] {
        close(&json[k], v, &format!("{what}.{k}"));
    }
}

fn layer_image(r: &Rendered, name: &str) -> Image {
    let l = r.layers.iter().find(|l| l.name == name).unwrap();
    Image {
        width: r.color.width,
        height: r.color.height,
        pixels: l
            .data
            .chunks_exact(3)
            .map(|c| Vec4::new(c[0], c[1], c[2], 1.0))
            .collect(),
    }
}

#[test]
fn every_file_is_written() {
    let Some(dir) = output() else { return };
    for f in FILES {
        let len = std::fs::metadata(dir.join(f))
            .unwrap_or_else(|e| panic!("{f}: {e}"))
            .len();
        assert!(len > 0, "{f} is empty");
    }
    for f in FILES.iter().filter(|f| f.ends_with(".png")) {
        let img = read_png(&dir.join(f), illum::image::Encoding::Linear).unwrap();
        assert_eq!(img.width, SIZE, "{f}");
        // The two error maps carry their colour bar below the picture.
        if ["difference.png", "flip.png"].contains(f) {
            assert!(img.height > SIZE + 8, "{f}: {}", img.height);
        } else {
            assert_eq!(img.height, SIZE, "{f}");
        }
    }
    // No temporary files are left behind by the atomic writes.
    let names: Vec<_> = std::fs::read_dir(dir).unwrap().collect();
    assert_eq!(names.len(), FILES.len());
}

#[test]
fn summary_agrees_with_metrics_recomputed_from_the_exrs() {
    let Some(dir) = output() else { return };
    let s = summary(dir);
    let local = read_exr(&dir.join("local.exr")).unwrap();
    let global = read_exr(&dir.join("global.exr")).unwrap();
    let m = metrics::compare(&local.color, &global.color).unwrap();
    check_metrics(&s["local_vs_global"], &m, "local_vs_global");
    check_metrics(
        &s["reference"]["local"],
        &metrics::compare(&local.color, &grey()).unwrap(),
        "reference.local",
    );
    check_metrics(
        &s["reference"]["global"],
        &metrics::compare(&global.color, &grey()).unwrap(),
        "reference.global",
    );

    // The local parts add up to the local image.
    let direct = layer_image(&local, "direct");
    let ambient = layer_image(&local, "ambient");
    for ((l, d), a) in local
        .color
        .pixels
        .iter()
        .zip(&direct.pixels)
        .zip(&ambient.pixels)
    {
        assert!(
            (l.truncate() - d.truncate() - a.truncate())
                .abs()
                .max_element()
                < 1e-5
        );
    }
    assert!(s["parts"]["local_ambient"].as_f64().unwrap() > 0.0);

    // The fit, recomputed from the probe layer, and RMSE before = the metrics' RMSE.
    let probe = layer_image(&local, "ambient_probe");
    let (fit, _) = compare::fit_ambient(&local.color, [0.1; 3], &probe, &global.color).unwrap();
    for c in 0..3 {
        close(
            &s["ambient_fit"]["ambient"][c],
            fit.ambient[c].unwrap(),
            "ambient_fit.ambient",
        );
    }
    close_channels(&s["ambient_fit"]["rmse_before"], &m.rmse, "rmse_before");
    close(
        &s["ambient_fit"]["mse_reduction"],
        fit.mse_reduction,
        "mse_reduction",
    );
    close_channels(
        &s["ambient_fit"]["rmse_after"],
        &fit.rmse_after,
        "rmse_after",
    );
    // Least squares can only lower the error it minimises.
    assert!(fit.rmse_after.all <= fit.rmse_before.all);

    // The tracer's direct and indirect layers add up to its image.
    let gd = layer_image(&global, "direct");
    let gi = layer_image(&global, "indirect");
    let sum = |img: &Image| metrics::mean_luminance(img).unwrap();
    close(
        &s["parts"]["global_direct"],
        sum(&gd),
        "parts.global_direct",
    );
    assert!(
        (sum(&gd) + sum(&gi) - sum(&global.color)).abs() < 1e-5 * sum(&global.color),
        "direct + indirect != global"
    );
    // The box is closed around the light: the shadow mask finds the blocks' shadows.
    let frac = s["shadow"]["shadowed_fraction"].as_f64().unwrap();
    assert!(frac > 0.01 && frac < 0.5, "{frac}");
}

#[test]
fn a_reference_of_the_wrong_size_is_a_clear_error() {
    let mut scene = illum::scene::Scene::default();
    scene.settings.width = 8;
    scene.settings.height = 8;
    let opts = CompareOptions {
        raster: RasterOptions::default(),
        trace: TraceOptions::from_scene(&scene),
        reference: Some(Reference {
            name: "ref.png".into(),
            image: Image::new(4, 4, Vec4::ONE),
        }),
    };
    let err = compare::compare(&scene, &opts).unwrap_err().to_string();
    assert!(err.contains("ref.png") && err.contains("4x4"), "{err}");
}

/// Debian's `chromium`, or `None` (printed) when absent outside CI.
fn chromium() -> Option<PathBuf> {
    for name in ["chromium", "chromium-browser", "google-chrome"] {
        if let Ok(out) = Command::new("which").arg(name).output()
            && out.status.success()
        {
            return Some(PathBuf::from(String::from_utf8_lossy(&out.stdout).trim()));
        }
    }
    assert!(
        !ci(),
        "CI is set but chromium is not installed (apt-get install chromium)"
    );
    eprintln!("skipping: chromium is not installed (apt-get install chromium)");
    None
}

struct Page {
    dom: String,
    console: Vec<String>,
}

/// Loads `page` in headless Chromium and returns the DOM after the load event and the page's
/// console lines from the log.
fn load(browser: &Path, page: &Path, screenshot: Option<&Path>) -> Page {
    let profile = tempfile::tempdir().unwrap();
    let mut cmd = Command::new(browser);
    cmd.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--no-first-run",
        "--hide-scrollbars",
        "--enable-logging=stderr",
        "--v=0",
    ])
    .arg(format!("--user-data-dir={}", profile.path().display()));
    match screenshot {
        Some(p) => cmd
            .arg("--window-size=1200,2400")
            .arg(format!("--screenshot={}", p.display())),
        None => cmd.arg("--dump-dom"),
    };
    // Files, not pipes: Chromium logs a lot, and a full pipe would block it.
    let (out_path, err_path) = (profile.path().join("stdout"), profile.path().join("stderr"));
    let mut child = cmd
        .arg(format!("file://{}", page.display()))
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&out_path).unwrap())
        .stderr(std::fs::File::create(&err_path).unwrap())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > Duration::from_secs(90) {
            let _ = child.kill();
            panic!("chromium did not finish within 90 s");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let stderr = std::fs::read_to_string(&err_path).unwrap_or_default();
    Page {
        dom: std::fs::read_to_string(&out_path).unwrap_or_default(),
        console: stderr
            .lines()
            .filter(|l| l.contains("CONSOLE") || l.contains("Uncaught"))
            .map(String::from)
            .collect(),
    }
}

fn title(dom: &str) -> &str {
    let start = dom.find("<title>").map_or(0, |i| i + 7);
    let end = dom[start..].find("</title>").map_or(start, |i| start + i);
    &dom[start..end]
}

fn decoded(dom: &str) -> Option<usize> {
    let i = dom.find("data-decoded=\"")? + 14;
    dom[i..].split('"').next()?.parse().ok()
}

#[test]
fn report_loads_in_headless_chromium() {
    let Some(dir) = output() else { return };
    let Some(browser) = chromium() else { return };
    let report = dir.join("report.html");
    let html = std::fs::read_to_string(&report).unwrap();
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "network reference"
    );
    let images = html.matches("<img ").count();
    assert!(images >= 10, "{images}");

    let page = load(&browser, &report, None);
    assert!(page.console.is_empty(), "console: {:#?}", page.console);
    assert_eq!(
        title(&page.dom),
        "ok",
        "dom: {}",
        &page.dom[..page.dom.len().min(400)]
    );
    assert_eq!(decoded(&page.dom), Some(images));

    // The same check fails on a page with a broken image and a script error.
    let broken = dir.join("broken.html");
    let bad = html
        .replacen("data:image/png;base64,", "data:image/png;base64,AAAA", 1)
        .replacen(
            "<script>",
            "<script>undefinedFunction();</script><script>",
            1,
        );
    std::fs::write(&broken, bad).unwrap();
    let page = load(&browser, &broken, None);
    std::fs::remove_file(&broken).unwrap();
    assert!(!page.console.is_empty(), "the script error was not logged");
    assert_ne!(title(&page.dom), "ok");
    assert!(decoded(&page.dom).is_some_and(|n| n < images));

    // A screenshot, kept in target/ for a person to look at.
    let shot = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("compare-report.png");
    load(&browser, &report, Some(&shot));
    let png = read_png(&shot, illum::image::Encoding::Linear).unwrap();
    let first = png.pixels[0];
    assert!(
        png.pixels
            .iter()
            .any(|p| (*p - first).abs().max_element() > 0.1)
    );
}

#[test]
fn cli_compare_writes_the_report_and_rejects_two_stopping_rules() {
    let exe = env!("CARGO_BIN_EXE_illum");
    let scene = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/cbox-point.toml");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cmp");
    let both = Command::new(exe)
        .args(["compare", "--spp", "2", "--time", "1s", "-o"])
        .arg(&out)
        .arg(&scene)
        .output()
        .unwrap();
    assert!(!both.status.success());
    assert!(String::from_utf8_lossy(&both.stderr).contains("--time"));
    if output().is_none() {
        return; // no Vulkan: already reported
    }
    let run = Command::new(exe)
        .args(["compare", "--width", "32", "--height", "24", "--spp", "2"])
        .args(["--shading", "phong", "--no-progress", "-o"])
        .arg(&out)
        .arg(&scene)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(String::from_utf8_lossy(&run.stdout).contains("fitted ambient"));
    let s = summary(&out);
    assert_eq!(s["global"]["spp_mean"], 2.0);
    assert_eq!(
        (s["width"].as_u64(), s["height"].as_u64()),
        (Some(32), Some(24))
    );
    assert_eq!(s["local"]["shading"], "phong");
    assert!(out.join("report.html").is_file());
}

#[test]
fn with_lighting_off_nothing_depends_on_ambient() {
    if output().is_none() {
        return;
    }
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut scene = load_scene(&root.join("scenes/cbox-point.toml")).unwrap();
    scene.settings.width = 24;
    scene.settings.height = 24;
    scene.light_model.lighting = false;
    scene.light_model.ambient = glam::Vec3::splat(0.3);
    let mut trace = TraceOptions::from_scene(&scene);
    trace.spp = 1;
    let opts = CompareOptions {
        raster: RasterOptions::default(),
        trace,
        reference: None,
    };
    let c = compare::compare(&scene, &opts).unwrap();
    assert_eq!(c.fit.ambient, [None, None, None]);
    assert!(
        c.local
            .ambient
            .pixels
            .iter()
            .all(|p| p.truncate() == glam::Vec3::ZERO)
    );
    assert_eq!(c.local.direct, c.local.hdr);
}

#[test]
fn local_parts_match_the_ambient_terms_by_hand() {
    if output().is_none() {
        return;
    }
    use illum::scene::{Camera, FacedMaterial, Light, Material, Object, Scene, primitives};
    // A floor seen from above, K_a = (0.5, 0.25, 1), global ambient 0.2, one light with
    // ambient 0.1 (no attenuation): the ambient part is K_a·0.3, the probe K_a.
    let ka = glam::Vec3::new(0.5, 0.25, 1.0);
    let mut scene = Scene {
        camera: Camera::LookAt {
            eye: glam::Vec3::new(0.0, 3.0, 0.01),
            target: glam::Vec3::ZERO,
            up: glam::Vec3::Y,
            fovy_deg: 40.0,
            near: 0.1,
            far: 10.0,
        },
        lights: vec![Light {
            ambient: glam::Vec3::splat(0.1),
            position: Vec4::new(0.0, 1.0, 0.0, 0.0),
            ..Light::gl_light0()
        }],
        objects: vec![Object {
            name: "floor".into(),
            mesh: std::sync::Arc::new(primitives::plane(2, 2, 8.0)),
            material: FacedMaterial::both(Material {
                ambient: ka,
                emission: glam::Vec3::splat(0.05),
                ..Material::default()
            }),
            transform: glam::Mat4::IDENTITY,
            shading: None,
        }],
        ..Scene::default()
    };
    scene.light_model.ambient = glam::Vec3::splat(0.2);
    scene.settings.width = 16;
    scene.settings.height = 16;
    let parts =
        compare::local_parts::render_local_parts(&scene, &RasterOptions::default()).unwrap();
    // Directional light straight down on a +y floor: diffuse 0.8, plus emission 0.05.
    let direct = glam::Vec3::splat(0.8 + 0.05);
    for i in 0..parts.hdr.pixels.len() {
        let close = |a: Vec4, b: glam::Vec3| (a.truncate() - b).abs().max_element() < 1e-5;
        assert!(
            close(parts.ambient.pixels[i], ka * 0.3),
            "{}",
            parts.ambient.pixels[i]
        );
        assert!(
            close(parts.probe.pixels[i], ka),
            "{}",
            parts.probe.pixels[i]
        );
        assert!(
            close(parts.direct.pixels[i], direct),
            "{}",
            parts.direct.pixels[i]
        );
        assert!(close(parts.hdr.pixels[i], direct + ka * 0.3));
    }
}
