//! What `illum render` puts in an EXR besides colour: header attributes that say how it was
//! made (read back by illum and by OpenEXR's own `exrheader`), an alpha channel, and
//! world-space `position` / `normal` layers that mean the same in both renderers.
//!
//! The scene: a camera at (5, 0, 0) looking at the origin with a 90° field of view over a
//! square image, and a large quad in the plane x = 0 facing it. Every expected number below
//! follows from that geometry by hand: the world normal is +x, the eye-space normal +z, the
//! centre pixel sees the origin at eye-space z = −5, and the world point (0, 5, 5) lies at the
//! image's top-left corner.

#[path = "cli_support/mod.rs"]
mod cli_support;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, SystemTime};

use cli_support::illum;
use glam::{Vec3, Vec4};
use illum::image::{Rendered, read_exr, read_exr_matrices, read_exr_metadata};

const SCENE: &str = r#"
name = "facing-quad"

[camera]
eye = [5, 0, 0]
target = [0, 0, 0]
up = [0, 1, 0]
fovy = 90
near = 0.1
far = 100

[render]
width = 16
height = 16
background = [0, 0, 0, 0]

[[light]]
position = [5, 0, 0, 1]

# The plane faces +y; turned -90 degrees about z it faces +x, the camera.
[[object]]
name = "wall"
mesh = { kind = "plane", size = 40 }
rotate = { axis = [0, 0, 1], angle = -90 }
material = "brass"
"#;

fn render(dir: &Path, mode: &str, extra: &[&str]) -> PathBuf {
    let scene = dir.join("quad.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let out = dir.join(format!("{mode}.exr"));
    let mut args = vec![
        "render",
        scene.to_str().unwrap(),
        "--mode",
        mode,
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = illum(&args, dir);
    assert!(
        o.status.success(),
        "illum {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

fn layer<'a>(r: &'a Rendered, name: &str) -> &'a [f32] {
    &r.layers
        .iter()
        .find(|l| l.name == name)
        .unwrap_or_else(|| panic!("no layer {name}"))
        .data
}

/// The centre pixel's value of a three-channel layer (the 16×16 image's pixel (8, 8)).
fn centre(r: &Rendered, name: &str) -> Vec3 {
    let i = 3 * (8 * 16 + 8);
    Vec3::from_slice(&layer(r, name)[i..i + 3])
}

#[test]
fn global_exr_header_says_how_it_was_made() {
    let dir = tempfile::tempdir().unwrap();
    let before = SystemTime::now() - Duration::from_secs(2);
    let exr = render(dir.path(), "global", &["--spp", "4", "--seed", "7"]);
    let m = read_exr_metadata(&exr).unwrap();
    let software = m.software.unwrap();
    assert_eq!(software, format!("illum {}", env!("CARGO_PKG_VERSION")));
    let command = m.command_line.unwrap();
    assert!(
        command.contains("render") && command.contains("--seed 7") && command.contains("quad.toml"),
        "{command}"
    );
    assert_eq!(m.scene.as_deref(), Some("facing-quad"));
    assert_eq!(m.renderer.as_deref(), Some("global"));
    assert_eq!(m.seed, Some(7));
    let spp = m.spp.unwrap();
    assert_eq!((spp.min, spp.max, spp.mean), (4, 4, 4.0));
    let seconds = m.render_seconds.unwrap();
    assert!(seconds > 0.0 && seconds < 60.0, "{seconds}");
    let date = m.date.unwrap();
    assert!(date >= before && date <= SystemTime::now() + Duration::from_secs(2));

    let (to_camera, to_ndc) = read_exr_matrices(&exr).unwrap();
    let (to_camera, to_ndc) = (to_camera.unwrap(), to_ndc.unwrap());
    // OpenEXR's camera space has z forward: the origin, 5 ahead, is at z = +5.
    let origin = to_camera.transform_point3(Vec3::ZERO);
    assert!(
        origin.abs_diff_eq(Vec3::new(0.0, 0.0, 5.0), 1e-5),
        "{origin}"
    );
    let eye = to_camera.transform_point3(Vec3::new(5.0, 0.0, 0.0));
    assert!(eye.abs_diff_eq(Vec3::ZERO, 1e-5), "{eye}");
    // +y world is up, +z world is the image's left (the camera looks along −x).
    let up = to_camera.transform_vector3(Vec3::Y);
    assert!(up.abs_diff_eq(Vec3::Y, 1e-6), "{up}");
    let ndc = |p: Vec3| {
        let h = to_ndc * p.extend(1.0);
        Vec3::new(h.x / h.w, h.y / h.w, h.z / h.w)
    };
    let c = ndc(Vec3::ZERO);
    assert!((c.x - 0.5).abs() < 1e-5 && (c.y - 0.5).abs() < 1e-5, "{c}");
    let top_left = ndc(Vec3::new(0.0, 5.0, 5.0));
    assert!(
        top_left.x.abs() < 1e-5 && top_left.y.abs() < 1e-5,
        "{top_left}"
    );
    let bottom_right = ndc(Vec3::new(0.0, -5.0, -5.0));
    assert!(
        (bottom_right.x - 1.0).abs() < 1e-5 && (bottom_right.y - 1.0).abs() < 1e-5,
        "{bottom_right}"
    );
}

#[test]
fn local_exr_header_names_the_renderer_and_has_no_samples() {
    let dir = tempfile::tempdir().unwrap();
    let exr = render(dir.path(), "local", &[]);
    let m = read_exr_metadata(&exr).unwrap();
    assert_eq!(m.renderer.as_deref(), Some("local"));
    assert_eq!(m.scene.as_deref(), Some("facing-quad"));
    assert!(m.software.unwrap().starts_with("illum "));
    assert!(m.render_seconds.unwrap() > 0.0);
    assert_eq!((m.seed, m.spp), (None, None));
    let (to_camera, _) = read_exr_matrices(&exr).unwrap();
    let origin = to_camera.unwrap().transform_point3(Vec3::ZERO);
    assert!(
        origin.abs_diff_eq(Vec3::new(0.0, 0.0, 5.0), 1e-5),
        "{origin}"
    );
}

/// OpenEXR's reference implementation reads the header: every attribute with its type.
#[test]
fn exrheader_reads_the_attributes() {
    let dir = tempfile::tempdir().unwrap();
    let exr = render(dir.path(), "global", &["--spp", "2", "--seed", "3"]);
    let o = Command::new("exrheader")
        .arg(&exr)
        .output()
        .expect("exrheader (Debian's `openexr`, installed by scripts/setup.sh)");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    for expected in [
        "software (type string): \"illum ",
        "commandLine (type string): ",
        "scene (type string): \"facing-quad\"",
        "renderer (type string): \"global\"",
        "seed (type string): \"3\"",
        "sppMin (type int): 2",
        "sppMax (type int): 2",
        "sppMean (type float): 2",
        "renderTimeSeconds (type float): ",
        "capDate (type string): \"20",
        "worldToCamera (type m44f):",
        "worldToNDC (type m44f):",
        "position.X, 32-bit floating-point",
        "normal_eye.Z, 32-bit floating-point",
        "A, 32-bit floating-point",
    ] {
        assert!(text.contains(expected), "`{expected}` not in:\n{text}");
    }
}

/// `position` and `normal` are world space in both renderers, `*_eye` eye space; the colour
/// has an alpha channel from the background (0 here) and coverage.
#[test]
fn both_renderers_write_world_and_eye_layers_and_alpha() {
    let dir = tempfile::tempdir().unwrap();
    let local = read_exr(render(dir.path(), "local", &["--aov"])).unwrap();
    let global = read_exr(render(dir.path(), "global", &["--spp", "4"])).unwrap();
    // The local renderer reads the pixel centre; the tracer averages 4 samples over the pixel.
    for (name, r, tol) in [("local", &local, 1e-3), ("global", &global, 0.2)] {
        let n = centre(r, "normal");
        assert!(n.abs_diff_eq(Vec3::X, 1e-4), "{name} normal {n}");
        let n_eye = centre(r, "normal_eye");
        assert!(
            n_eye.abs_diff_eq(Vec3::Z, 1e-4),
            "{name} normal_eye {n_eye}"
        );
        // Pixel (8, 8) looks half a pixel off the axis: tan(45°)·5 / 8 per pixel, half of it.
        let half = 5.0 / 16.0;
        let p = centre(r, "position");
        let expected = Vec3::new(0.0, -half, -half);
        assert!(p.abs_diff_eq(expected, tol), "{name} position {p}");
        let p_eye = centre(r, "position_eye");
        assert!(
            p_eye.abs_diff_eq(Vec3::new(half, -half, -5.0), tol),
            "{name} position_eye {p_eye}"
        );
        let a = r.color.get(8, 8).w;
        assert_eq!(a, 1.0, "{name}: a covered pixel is opaque");
    }
    let indirect = layer(&global, "indirect");
    assert!(indirect.iter().all(|&v| v >= 0.0));
}

/// A pixel that sees only the background takes its alpha, 0 here.
#[test]
fn alpha_is_the_background_where_nothing_is_hit() {
    let dir = tempfile::tempdir().unwrap();
    let scene = SCENE.replace("size = 40", "size = 4");
    std::fs::write(dir.path().join("quad.toml"), &scene).unwrap();
    let out = dir.path().join("small.exr");
    let o = illum(
        &[
            "render",
            "quad.toml",
            "--mode",
            "global",
            "--spp",
            "2",
            "-o",
            out.to_str().unwrap(),
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = read_exr(&out).unwrap();
    assert_eq!(r.color.get(0, 0), Vec4::ZERO);
    assert_eq!(r.color.get(8, 8).w, 1.0);
}
