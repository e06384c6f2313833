//! `illum::compare` end to end on a small Cornell box (64x64, 8 spp): every file is written,
//! `summary.json` agrees with metrics recomputed from the written EXRs, the local parts add up,
//! and `report.html` loads in headless Chromium with every image decoded, every canvas drawn
//! and no console error; its probe, display switch, A/B toggle and layout (at 1400 and 400 px)
//! are driven there by an injected script and checked against the written EXRs.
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
        let mut scene = load_scene(root.join("scenes/cbox-point.toml")).unwrap();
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
        let img = read_png(dir.join(f), illum::image::Encoding::Linear).unwrap();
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
    let local = read_exr(dir.join("local.exr")).unwrap();
    let global = read_exr(dir.join("global.exr")).unwrap();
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
    load_at(browser, page, screenshot, 1200)
}

/// [`load`] in a window `window_width` CSS pixels wide.
fn load_at(browser: &Path, page: &Path, screenshot: Option<&Path>, window_width: u32) -> Page {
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
        None => cmd
            .arg(format!("--window-size={window_width},1000"))
            .arg("--dump-dom"),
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
    attribute(dom, "data-decoded")?.parse().ok()
}

fn attribute(dom: &str, name: &str) -> Option<String> {
    let key = format!("{name}=\"");
    let i = dom.find(&key)? + key.len();
    Some(dom[i..].split('"').next()?.to_string())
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
    assert!(images >= 3, "{images}");
    let canvases = html.matches("<canvas ").count();
    assert_eq!(canvases, 11);

    let page = load(&browser, &report, None);
    assert!(page.console.is_empty(), "console: {:#?}", page.console);
    assert_eq!(
        title(&page.dom),
        "ok",
        "dom: {}",
        &page.dom[..page.dom.len().min(400)]
    );
    assert_eq!(decoded(&page.dom), Some(images));
    assert_eq!(
        attribute(&page.dom, "data-drawn"),
        Some(canvases.to_string())
    );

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
fn cli_compare_writes_the_report_and_needs_a_stopping_rule() {
    let exe = env!("CARGO_BIN_EXE_illum");
    let scene = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/cbox-point.toml");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cmp");
    let both = Command::new(exe)
        .args(["compare", "--spp", "0", "-o"])
        .arg(&out)
        .arg(&scene)
        .output()
        .unwrap();
    // --spp 0 (no sample limit) with no time budget or target error, as in `render`.
    assert_eq!(both.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&both.stderr).contains("--time"));
    // The display options are render's: the same values, refused the same way (exit 2).
    let bad = Command::new(exe)
        .args(["compare", "--exposure", "nan", "-o"])
        .arg(&out)
        .arg(&scene)
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--exposure"));
    if output().is_none() {
        return; // no Vulkan: already reported
    }
    let run = Command::new(exe)
        .args(["compare", "--width", "32", "--height", "24", "--spp", "2"])
        .args([
            "--shading",
            "phong",
            "--no-progress",
            "--encoding",
            "srgb",
            "-o",
        ])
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
    // --encoding srgb: the render PNGs are sRGB-encoded; error maps stay as they were.
    let exr = read_exr(out.join("global.exr")).unwrap().color;
    let png = read_png(out.join("global.png"), illum::image::Encoding::Srgb).unwrap();
    for (p, e) in png.pixels.iter().zip(&exr.pixels) {
        let want = e.truncate().clamp(glam::Vec3::ZERO, glam::Vec3::ONE);
        assert!(
            (p.truncate() - want).abs().max_element() < 0.01,
            "{p} vs {e}"
        );
    }
    // The report opens in the same display and says how to reproduce the run.
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("\"encoding\":\"srgb\""));
    let reproduce = &html[html.find("id=\"reproduce\"").unwrap()..];
    assert!(
        reproduce.contains("compare --width 32 --height 24 --spp 2"),
        "{reproduce}"
    );
    assert!(reproduce.contains(env!("CARGO_PKG_VERSION")));
    assert!(reproduce.contains("<dt>seed</dt><dd>0</dd>"));
    assert!(reproduce.contains("<dt>date</dt><dd>20"));
}

#[test]
fn with_lighting_off_nothing_depends_on_ambient() {
    if output().is_none() {
        return;
    }
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut scene = load_scene(root.join("scenes/cbox-point.toml")).unwrap();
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
        animation: None,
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

/// Drives the page as a reader would: moves the pointer over pixel (X, Y) of the local
/// canvas, switches the display, presses A/B keys and measures the layout; writes what it saw
/// as JSON into `<pre id="test-out">`.
const DRIVER: &str = r#"<script>
window.addEventListener('load', function () {
  var X = @X, Y = @Y, out = {};
  var cfg = JSON.parse(document.getElementById('config').textContent), W = cfg.width, H = cfg.height;
  var local = document.querySelector('canvas.render[data-img=local]');
  var global = document.querySelector('canvas.render[data-img=global]');
  var r = local.getBoundingClientRect();
  local.dispatchEvent(new MouseEvent('mousemove', { bubbles: true,
    clientX: r.left + (X + 0.5) * r.width / W, clientY: r.top + (Y + 0.5) * r.height / H }));
  var probe = document.getElementById('probe');
  var rgb = function (id) { return document.getElementById(id).getAttribute('data-rgb').split(' ').map(Number); };
  out.probe = { x: +probe.getAttribute('data-x'), y: +probe.getAttribute('data-y'),
    local: rgb('probe-local'), global: rgb('probe-global'), diff: rgb('probe-diff') };
  var px = function () { return Array.from(global.getContext('2d').getImageData(X, Y, 1, 1).data.slice(0, 3)); };
  var radio = function (v) { document.querySelector('input[name=display][value=' + v + ']').click(); };
  out.initial = px();
  radio('srgb'); out.srgb = px();
  radio('exposure');
  var ev = document.getElementById('ev'); ev.value = 2; ev.dispatchEvent(new Event('input'));
  out.exposure = px();
  radio('linear'); out.linear = px();
  var ab = document.getElementById('ab'), key = function (k) {
    document.dispatchEvent(new KeyboardEvent('keydown', { key: k, bubbles: true })); return ab.getAttribute('data-showing'); };
  out.keys = [key('b'), key(' '), key(' '), key('a'), key('s')];
  var box = function (el) { var b = el.getBoundingClientRect(); return [b.left, b.right]; };
  out.window = window.innerWidth;
  out.scroll_width = document.documentElement.scrollWidth;
  var main = document.querySelector('main'), ms = getComputedStyle(main);
  out.content = main.clientWidth - parseFloat(ms.paddingLeft) - parseFloat(ms.paddingRight);
  out.pair = [box(local), box(global)];
  out.slider = box(document.getElementById('pos'));
  out.labels = Array.from(document.querySelectorAll('.cbar .ticks span')).map(function (s) {
    return [box(s), box(s.closest('figure'))]; });
  var zoom = document.getElementById('zoom'); zoom.value = '2'; zoom.dispatchEvent(new Event('change'));
  out.zoomed = [local.getBoundingClientRect().width, local.parentNode.scrollWidth];
  var pre = document.createElement('pre'); pre.id = 'test-out'; pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
});
</script></body>"#;

/// A pixel whose values are well inside (0, 1) in both images, so every display differs there,
/// and unlike its neighbours and its mirror (y, x), so a probe reading the wrong pixel fails.
fn mid_pixel(local: &Image, global: &Image) -> (u32, u32) {
    let ok = |p: Vec4| p.truncate().min_element() > 0.02 && p.truncate().max_element() < 0.7;
    let unlike = |img: &Image, x: u32, y: u32| {
        let v = img.get(x, y);
        [(y, x), (x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)]
            .iter()
            .all(|&(a, b)| img.get(a, b) != v)
    };
    (SIZE * 8..SIZE * (SIZE - 8))
        .map(|i| (i % SIZE, i / SIZE))
        .filter(|&(x, y)| x > 8 && x < SIZE - 8 && x.abs_diff(y) > 4)
        .find(|&(x, y)| {
            ok(local.get(x, y))
                && ok(global.get(x, y))
                && unlike(local, x, y)
                && unlike(global, x, y)
        })
        .expect("no mid-grey pixel in the Cornell box")
}

fn driven(browser: &Path, dir: &Path, x: u32, y: u32, width: u32) -> Value {
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    let script = DRIVER
        .replace("@X", &x.to_string())
        .replace("@Y", &y.to_string());
    let page = dir.join(format!("driven-{width}.html"));
    std::fs::write(&page, html.replacen("</body>", &script, 1)).unwrap();
    let loaded = load_at(browser, &page, None, width);
    std::fs::remove_file(&page).unwrap();
    // The driver's own repeated getImageData draws a performance hint; anything else fails.
    let console: Vec<_> = loaded
        .console
        .iter()
        .filter(|l| !l.contains("willReadFrequently"))
        .collect();
    assert!(console.is_empty(), "console: {console:#?}");
    assert_eq!(title(&loaded.dom), "ok");
    let start = loaded
        .dom
        .find("<pre id=\"test-out\">")
        .expect("driver ran")
        + 19;
    let end = start + loaded.dom[start..].find("</pre>").unwrap();
    serde_json::from_str(&loaded.dom[start..end].replace("&amp;", "&")).unwrap()
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn report_probe_display_switch_and_keys_work_in_chromium() {
    use illum::image::{DisplayTransform, Encoding, Tonemap};
    let Some(dir) = output() else { return };
    let Some(browser) = chromium() else { return };
    let local = read_exr(dir.join("local.exr")).unwrap().color;
    let global = read_exr(dir.join("global.exr")).unwrap().color;
    let (x, y) = mid_pixel(&local, &global);
    let out = driven(&browser, dir, x, y, 1400);

    // The probe reads both linear values and their difference at the pixel under the pointer.
    let p = &out["probe"];
    assert_eq!(
        (p["x"].as_u64(), p["y"].as_u64()),
        (Some(x as u64), Some(y as u64))
    );
    let (l, g) = (local.get(x, y), global.get(x, y));
    for c in 0..3 {
        assert_eq!(numbers(&p["local"])[c] as f32, l[c], "local channel {c}");
        assert_eq!(numbers(&p["global"])[c] as f32, g[c], "global channel {c}");
        let d = numbers(&p["diff"])[c];
        assert!(
            (d - (l[c] as f64 - g[c] as f64)).abs() < 1e-6,
            "difference channel {c}"
        );
    }

    // Each display draws the global render as the PNG writer's transform would (±1 code value
    // for f64 against f32 rounding); the default is the written global.png (linear, as OpenGL).
    let code = |d: DisplayTransform| {
        d.apply(g.truncate())
            .to_array()
            .map(|v| (v * 255.0).round() as f64)
    };
    let srgb = DisplayTransform {
        encoding: Encoding::Srgb,
        ..DisplayTransform::default()
    };
    let png = read_png(dir.join("global.png"), illum::image::Encoding::Linear).unwrap();
    let written = png
        .get(x, y)
        .truncate()
        .to_array()
        .map(|v| (v * 255.0).round() as f64);
    for (name, want) in [
        ("initial", written),
        ("linear", code(DisplayTransform::default())),
        ("srgb", code(srgb)),
        (
            "exposure",
            code(DisplayTransform {
                exposure: 2.0,
                tonemap: Tonemap::Clamp,
                ..srgb
            }),
        ),
    ] {
        let got = numbers(&out[name]);
        for c in 0..3 {
            assert!(
                (got[c] - want[c]).abs() <= 1.0,
                "{name}: canvas {got:?}, expected {want:?}"
            );
        }
    }
    assert_ne!(
        numbers(&out["srgb"]),
        numbers(&out["linear"]),
        "the switch changed nothing"
    );

    // A shows local, B global, space flips, S splits again.
    let keys: Vec<&str> = out["keys"]
        .as_array()
        .unwrap()
        .iter()
        .map(|k| k.as_str().unwrap())
        .collect();
    assert_eq!(keys, ["global", "local", "global", "local", "split"]);

    // Zoom 2x: two CSS pixels per image pixel, scrolling inside the picture's frame.
    let zoomed = numbers(&out["zoomed"]);
    assert_eq!(zoomed[0], 2.0 * SIZE as f64, "{zoomed:?}");
}

/// [left, right] of an element, from the driver's JSON.
fn span(v: &Value) -> (f64, f64) {
    let n = numbers(v);
    (n[0], n[1])
}

#[test]
fn report_fills_a_wide_window_and_fits_a_phone() {
    let Some(dir) = output() else { return };
    let Some(browser) = chromium() else { return };
    for width in [1400, 400] {
        let out = driven(&browser, dir, 1, 1, width);
        let w = |k: &str| out[k].as_f64().unwrap();
        let content = w("content");
        let (a, b) = (span(&out["pair"][0]), span(&out["pair"][1]));
        let pair = if width >= 1000 { b.1 - a.0 } else { a.1 - a.0 };
        // The pair fills the content width (side by side when wide, one above the other on a
        // phone); nothing scrolls sideways.
        assert!(
            pair >= 0.9 * content,
            "{width} px: pair {pair} of {content}"
        );
        assert!(
            w("scroll_width") <= w("window"),
            "{width} px: page scrolls sideways"
        );
        if width >= 1000 {
            assert!(b.0 > a.1, "{width} px: the pair is not side by side");
        }
        // The slider is no wider than one picture of the pair.
        let s = span(&out["slider"]);
        assert!(
            s.1 - s.0 <= a.1 - a.0 + 1.0,
            "{width} px: slider {s:?}, picture {a:?}"
        );
        // Colour-bar labels stay inside their figure.
        for l in out["labels"].as_array().unwrap() {
            let (text, fig) = (span(&l[0]), span(&l[1]));
            assert!(
                text.0 >= fig.0 - 0.5 && text.1 <= fig.1 + 0.5,
                "{width} px: {l}"
            );
        }
    }
}

#[test]
fn shadow_mask_says_it_does_not_apply_without_opengl_lights() {
    if output().is_none() {
        return;
    }
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut scene = load_scene(root.join("scenes/cbox-area.toml")).unwrap();
    scene.settings.width = 16;
    scene.settings.height = 16;
    let mut trace = TraceOptions::from_scene(&scene);
    trace.spp = 1;
    let opts = CompareOptions {
        raster: RasterOptions::default(),
        trace,
        reference: None,
    };
    let c = compare::compare(&scene, &opts).unwrap();
    assert_eq!(c.shadow.lights, 0);
    let dir = tempfile::tempdir().unwrap();
    c.write(dir.path()).unwrap();
    let html = std::fs::read_to_string(dir.path().join("report.html")).unwrap();
    assert!(html.contains("id=\"shadow-na\"") && html.contains("does not apply"));
    assert!(!html.contains("alt=\"shadow mask\""));
    assert_eq!(summary(dir.path())["shadow"]["lights"], 0);
    // The point-lit box has its mask.
    let lit = std::fs::read_to_string(output().unwrap().join("report.html")).unwrap();
    assert!(lit.contains("alt=\"shadow mask\"") && !lit.contains("id=\"shadow-na\""));
}
