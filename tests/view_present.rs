//! The two ways a frame reaches `illum view`'s window (docs/viewer.md, "How it presents"): the
//! clamped local view with the identity display transform is blitted from the renderer's
//! 16-bit image into the swapchain on the GPU, with the legend's band copied over it; HDR
//! (RGBA32F colour) and an exposure send it through the CPU composition. Either way the
//! window as presented (`window_capture`) must equal the frame composed on the CPU
//! (`window_shot`) byte for byte, and the debug log must show which path drew each frame.

#[path = "cli_support/xvfb.rs"]
mod xvfb;

use std::process::Command;

const SCENE: &str = r#"[camera]
eye = [0.5, 1.5, 5.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fovy = 40.0

[[light]]
position = [2.0, 3.0, 4.0, 1.0]
diffuse = [1.6, 1.4, 1.2]
specular = [1.0, 1.0, 1.0]

[[object]]
mesh = { kind = "sphere", stacks = 24, slices = 32, radius = 1.0 }
material = { diffuse = [0.7, 0.3, 0.2], specular = [0.6, 0.6, 0.6], shininess = 30.0 }

[[object]]
mesh = { kind = "plane", size = 6.0 }
translate = [0.0, -1.0, 0.0]

[render]
width = 200
height = 150
"#;

/// Events that shoot the window both ways in the current state, as `NAME-shot.png` (composed
/// on the CPU) and `NAME-capture.png` (read back from the swapchain).
fn both_ways(name: &str) -> String {
    format!(
        "[[event]]\ndo = \"window_shot\"\nfile = \"{name}-shot.png\"\n\
         [[event]]\ndo = \"window_capture\"\nfile = \"{name}-capture.png\"\n"
    )
}

#[test]
fn the_window_shows_the_composed_frame_on_either_path() {
    let x = xvfb::Xvfb::start();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("scene.toml"), SCENE).unwrap();
    let mut events = both_ways("clamped");
    events.push_str("[[event]]\ndo = \"hdr\"\non = true\n");
    events.push_str(&both_ways("hdr"));
    events.push_str("[[event]]\ndo = \"exposure\"\nstops = 1.0\n");
    events.push_str(&both_ways("exposed"));
    events.push_str("[[event]]\ndo = \"quit\"\n");
    std::fs::write(d.join("events.toml"), events).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_illum"))
        .current_dir(d)
        .args([
            "view",
            "scene.toml",
            "--script",
            "events.toml",
            "--threads",
            "1",
        ])
        .env("DISPLAY", &x.display)
        .env_remove("WAYLAND_DISPLAY")
        .env("RUST_LOG", "illum::view::app::frame=debug")
        .output()
        .unwrap();
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{log}");
    let read = |name: &str| std::fs::read(d.join(name)).unwrap();
    for name in ["clamped", "hdr", "exposed"] {
        assert!(
            read(&format!("{name}-capture.png")) == read(&format!("{name}-shot.png")),
            "{name}: the presented window differs from the composed frame"
        );
    }
    assert!(
        read("hdr-shot.png") != read("exposed-shot.png"),
        "exposure did nothing"
    );
    // The clamped state went to the window on the GPU, the HDR and exposed ones on the CPU.
    let paths: Vec<&str> = log
        .lines()
        .filter_map(|l| l.split("view: frame (").nth(1))
        .filter_map(|r| r.split(')').next())
        .collect();
    let gpu = paths.iter().take_while(|p| **p == "gpu").count();
    assert!(gpu >= 2, "{log}");
    assert!(paths[gpu..].len() >= 4, "{log}");
    assert!(paths[gpu..].iter().all(|p| *p == "cpu"), "{log}");
}
