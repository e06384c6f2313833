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
//!
//! Beside each rate it prints the viewer's CPU time per orbiting frame, all its threads
//! (lavapipe's rasterizer and queue threads are the viewer's): the user + system time of the
//! orbiting run less that of a run of the same scene that only starts, draws its first frame
//! and quits, over the orbit's frames: the work a frame costs, which on 2 cores bounds the
//! frame time from below by half of it (docs/performance.md, "Session 13").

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

/// User + system time of the children waited for so far (this process's Xvfb is not).
fn children_cpu_seconds() -> f64 {
    // SAFETY: getrusage writes the struct it is given.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let rc = unsafe { libc::getrusage(libc::RUSAGE_CHILDREN, &mut usage) };
    assert_eq!(rc, 0, "getrusage");
    let seconds = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    seconds(usage.ru_utime) + seconds(usage.ru_stime)
}

/// The viewer's frames/s orbiting `scene` and its CPU milliseconds per orbiting frame.
fn frames_per_second(display: &str, dir: &Path, scene: &Path, panel: bool) -> (f64, f64) {
    let c0 = children_cpu_seconds();
    viewer_log(display, dir, scene, panel, 0);
    let c1 = children_cpu_seconds();
    let log = viewer_log(display, dir, scene, panel, FRAMES);
    let c2 = children_cpu_seconds();
    // The orbiting run less the one that starts, draws and quits: FRAMES more frames.
    let (start_up, orbiting) = (c1 - c0, c2 - c1);
    let line = log
        .lines()
        .find(|l| l.contains(" frames in "))
        .unwrap_or_else(|| panic!("no frame count in the log:\n{log}"));
    let rate = line
        .rsplit('(')
        .next()
        .and_then(|r| r.split(' ').next())
        .and_then(|r| r.parse().ok())
        .unwrap_or_else(|| panic!("cannot read the rate in `{line}`"));
    (rate, (orbiting - start_up) * 1e3 / FRAMES as f64)
}

/// The viewer's log of a run that opens `scene`, draws its first frame, orbits `frames` + 1
/// frames and quits.
fn viewer_log(display: &str, dir: &Path, scene: &Path, panel: bool, frames: usize) -> String {
    let mut script = String::new();
    if panel {
        script.push_str("[[event]]\ndo = \"panel\"\nopen = true\n");
    }
    for _ in 0..=frames {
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
    let log = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{log}");
    log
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
    println!("illum view, 1280x720, orbiting {FRAMES} frames, local view (CPU per frame):");
    println!("  {:<28} {:>27} {:>27}", "", "panel closed", "panel open");
    for (name, scene) in &scenes {
        let (closed, closed_cpu) = frames_per_second(&display, dir.path(), scene, false);
        let (open, open_cpu) = frames_per_second(&display, dir.path(), scene, true);
        println!(
            "  {name:<28} {closed:>7.1} frames/s ({closed_cpu:>5.1} ms) \
             {open:>7.1} frames/s ({open_cpu:>5.1} ms)"
        );
    }
    let _ = xvfb.kill();
    let _ = xvfb.wait();
}
