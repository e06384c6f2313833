//! `illum view` frames per second at 1280×720 while orbiting (every frame a new camera: upload,
//! draw, blit into the swapchain with the legend's band over it, present), in a real window
//! under Xvfb on lavapipe, for the default scene, the 37k-triangle spotlight scene and a
//! 1M-triangle sphere.
//!
//! `cargo bench --bench view` (starts its own Xvfb; needs `bash scripts/setup.sh`). The viewer
//! logs `view: N frames in T s` from the end of its first frame to quit; this prints that rate.
//! The path tracer is idle (local view), as while a user orbits in the local view. Each scene
//! runs twice: with the editing panel closed and open (egui laid out, tessellated and drawn
//! over every frame).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const FRAMES: usize = 60;

fn start_xvfb() -> (std::process::Child, String) {
    for n in 600..700 {
        if Path::new(&format!("/tmp/.X11-unix/X{n}")).exists()
            || Path::new(&format!("/tmp/.X{n}-lock")).exists()
        {
            continue;
        }
        let mut child = Command::new("Xvfb")
            .args([
                &format!(":{n}"),
                "-screen",
                "0",
                "1280x720x24",
                "-nolisten",
                "tcp",
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("Xvfb (bash scripts/setup.sh installs it)");
        let deadline = Instant::now() + Duration::from_secs(20);
        while Instant::now() < deadline {
            if Path::new(&format!("/tmp/.X11-unix/X{n}")).exists() {
                return (child, format!(":{n}"));
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = child.kill();
        let _ = child.wait();
    }
    panic!("no free X display number");
}

fn frames_per_second(display: &str, dir: &Path, scene: &Path, panel: bool) -> f64 {
    let mut script = String::new();
    if panel {
        script.push_str("[[event]]\ndo = \"panel\"\nopen = true\n");
    }
    for _ in 0..=FRAMES {
        script.push_str("[[event]]\ndo = \"orbit\"\nyaw_deg = 1.0\n");
    }
    script.push_str("[[event]]\ndo = \"quit\"\n");
    let events = dir.join("orbit.toml");
    std::fs::write(&events, script).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_illum"))
        .args(["-v", "view"])
        .arg(scene)
        .args(["--width", "1280", "--height", "720", "--script"])
        .arg(&events)
        .env("DISPLAY", display)
        .env("RUST_LOG", "illum::view=info")
        .output()
        .unwrap();
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{log}");
    let line = log
        .lines()
        .find(|l| l.contains(" frames in "))
        .unwrap_or_else(|| panic!("no frame count in the log:\n{log}"));
    line.rsplit('(')
        .next()
        .and_then(|r| r.split(' ').next())
        .and_then(|r| r.parse().ok())
        .unwrap_or_else(|| panic!("cannot read the rate in `{line}`"))
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    let sphere = dir.path().join("sphere-1m.toml");
    // 707 x 707 quads: 2 · 707² ≈ 1.0M triangles.
    std::fs::write(
        &sphere,
        "[camera]\neye = [0.0, 0.0, 3.5]\n[[light]]\nposition = [1.0, 1.0, 1.0, 0.0]\n\
         diffuse = [1.0, 1.0, 1.0]\nspecular = [1.0, 1.0, 1.0]\n[[object]]\n\
         mesh = { kind = \"sphere\", stacks = 707, slices = 707 }\n\
         material = { specular = [0.5, 0.5, 0.5], shininess = 40.0 }\n",
    )
    .unwrap();
    let (mut xvfb, display) = start_xvfb();
    let scenes = [
        ("default", root.join("scenes/default.toml")),
        (
            "spotlight (37k triangles)",
            root.join("scenes/spotlight.toml"),
        ),
        ("sphere (1M triangles)", sphere),
    ];
    println!("illum view, 1280x720, orbiting {FRAMES} frames, local view:");
    println!("  {:<28} {:>14} {:>14}", "", "panel closed", "panel open");
    for (name, scene) in &scenes {
        let closed = frames_per_second(&display, dir.path(), scene, false);
        let open = frames_per_second(&display, dir.path(), scene, true);
        println!("  {name:<28} {closed:>7.1} frames/s {open:>7.1} frames/s");
    }
    let _ = xvfb.kill();
    let _ = xvfb.wait();
}
