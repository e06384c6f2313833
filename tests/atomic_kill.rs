//! A process killed in the middle of writing an image never leaves a truncated target: the target
//! keeps its old contents and only a hidden `.NAME.illum-*.tmp` may remain (SIGKILL runs no
//! cleanup), which the next write to `NAME` removes. Ctrl-C (SIGINT) on the `illum` binary:
//! the first stops a render within a second and writes what it has; a second aborts with exit
//! 130 and leaves every file as it was; in local mode any Ctrl-C aborts and leaves no temporary.

#[path = "cli_support/mod.rs"]
mod cli_support;

use std::io::{BufRead, BufReader, Write};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use cli_support::scene;
use illum::image::write_atomic;

const CHILD_ENV: &str = "ILLUM_TEST_SLOW_WRITER_DIR";

/// Not a test of its own: the child process of the test below (hence ignored). It starts writing
/// `target.png` in the given directory, announces it, then keeps writing slowly until killed.
#[test]
#[ignore = "helper process started by killed_writer_leaves_the_old_target_intact"]
fn slow_writer_child() {
    let Ok(dir) = std::env::var(CHILD_ENV) else {
        eprintln!("slow_writer_child only runs as the child of the kill test; skipping");
        return;
    };
    let dir = Path::new(&dir);
    let _ = write_atomic(&dir.join("target.png"), |w| {
        w.write_all(&[1u8; 4096]).unwrap();
        w.flush().unwrap();
        std::fs::write(dir.join("started"), b"").unwrap();
        for _ in 0..200 {
            w.write_all(&[2u8; 4096]).unwrap();
            std::thread::sleep(Duration::from_millis(50));
        }
        Ok(())
    });
}

#[test]
fn killed_writer_leaves_the_old_target_intact() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("target.png");
    std::fs::write(&target, b"the previous image").unwrap();

    let mut child = Command::new(std::env::current_exe().unwrap())
        .args([
            "slow_writer_child",
            "--exact",
            "--ignored",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(CHILD_ENV, dir.path())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while !dir.path().join("started").exists() {
        assert!(
            started.elapsed() < Duration::from_secs(30),
            "child never started writing"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    child.kill().unwrap();
    child.wait().unwrap();

    assert_eq!(std::fs::read(&target).unwrap(), b"the previous image");
    let leftovers: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "target.png" && n != "started")
        .collect();
    assert_eq!(
        leftovers.len(),
        1,
        "the killed write left its temporary: {leftovers:?}"
    );
    assert!(
        leftovers
            .iter()
            .all(|n| n.starts_with(".target.png.illum-") && n.ends_with(".tmp")),
        "{leftovers:?}"
    );

    // The next write to the same target removes the killed write's temporary.
    write_atomic(&target, |w| {
        w.write_all(b"the next image").unwrap();
        Ok(())
    })
    .unwrap();
    assert_eq!(std::fs::read(&target).unwrap(), b"the next image");
    assert_eq!(entries(dir.path()), ["started", "target.png"]);
}

fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

fn sigint(child: &Child) {
    // SAFETY: kill sends a signal to the process we started; no memory is involved.
    let r = unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) };
    assert_eq!(r, 0, "kill -INT failed");
}

/// Starts `illum -v render ARGS` in `dir` and returns once the path tracer has begun
/// rendering (its log line), with the rest of stderr collected by a thread.
fn start_render(dir: &Path, args: &[&str]) -> (Child, std::thread::JoinHandle<String>) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_illum"))
        .arg("-v")
        .arg("render")
        .args(args)
        .current_dir(dir)
        .env_remove("RUST_LOG")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    let mut seen = String::new();
    loop {
        let line = lines
            .next()
            .unwrap_or_else(|| panic!("illum ended before rendering:\n{seen}"))
            .unwrap();
        seen.push_str(&line);
        seen.push('\n');
        if line.contains("path tracer: scene and BVH ready") {
            break;
        }
    }
    let rest = std::thread::spawn(move || {
        let mut all = seen;
        for line in lines {
            all.push_str(&line.unwrap_or_default());
            all.push('\n');
        }
        all
    });
    (child, rest)
}

/// [`start_render`] of the default scene at 1024×512, 64 spp, into `out`: its first pass (8 spp)
/// takes several seconds in a debug build.
fn start_long_render(dir: &Path, out: &Path) -> (Child, std::thread::JoinHandle<String>) {
    let args = ["--mode", "global", "--width", "1024", "--height", "512"];
    let scene = scene("default.toml");
    let out = out.to_str().unwrap();
    let mut all = vec![scene.as_str()];
    all.extend(args);
    all.extend(["--spp", "64", "--no-progress", "-o", out]);
    start_render(dir, &all)
}

/// Ctrl-C in the middle of a pass of several seconds (8 spp over 1024×512, a debug build) ends
/// the process within a second or so with the image written: complete, with the counts of the
/// unfinished pass in its `samples` layer (some pixels have their 8, the others none yet), each
/// pixel's mean over its own count.
#[test]
fn sigint_mid_pass_writes_what_was_rendered() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.exr");
    let (mut child, stderr) = start_long_render(dir.path(), &out);
    std::thread::sleep(Duration::from_millis(500));
    let sent = Instant::now();
    sigint(&child);
    let status = child.wait().unwrap();
    let took = sent.elapsed();
    let stderr = stderr.join().unwrap();
    eprintln!("exit {:.2} s after SIGINT", took.as_secs_f64());
    assert!(status.success(), "{status}: {stderr}");
    assert!(stderr.contains("stopped: interrupted"), "{stderr}");
    // One second is the target; a loaded two-core machine running a debug build gets slack.
    assert!(took < Duration::from_secs(3), "took {took:?}: {stderr}");

    let image = illum::image::read_exr(&out).unwrap();
    let samples = &image
        .layers
        .iter()
        .find(|l| l.name == "samples")
        .expect("samples layer")
        .data;
    let (min, max) = samples
        .iter()
        .fold((f32::MAX, 0f32), |(a, b), &c| (a.min(c), b.max(c)));
    assert!(
        max >= 8.0 && min < max,
        "counts {min}..{max}: not an unfinished pass"
    );
    for (p, &n) in image.color.pixels.iter().zip(samples) {
        assert!(p.is_finite(), "{p}");
        if n == 0.0 {
            assert_eq!(
                p.truncate(),
                glam::Vec3::ZERO,
                "a pixel without samples is black"
            );
        }
    }
    assert_eq!(entries(dir.path()), ["out.exr"]);
}

/// A second Ctrl-C aborts at once: exit 130, the existing output untouched, no temporary.
#[test]
fn second_sigint_aborts_and_keeps_the_old_output() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.exr");
    std::fs::write(&out, b"the previous image").unwrap();
    let (mut child, stderr) = start_long_render(dir.path(), &out);
    std::thread::sleep(Duration::from_millis(300));
    sigint(&child);
    // Long enough for the first to be handled (signals sent together may merge into one),
    // short of the time the 1024×512 image takes to convert and write.
    std::thread::sleep(Duration::from_millis(40));
    sigint(&child);
    let status = child.wait().unwrap();
    let stderr = stderr.join().unwrap();
    assert_eq!(status.code(), Some(130), "{stderr}");
    assert_eq!(std::fs::read(&out).unwrap(), b"the previous image");
    assert_eq!(entries(dir.path()), ["out.exr"]);
}

/// In local mode (no render to stop) Ctrl-C aborts at once, wherever it lands (loading,
/// rendering on lavapipe, writing): the output is the old file or the whole new one, and no
/// temporary is left (without a handler, SIGINT during the write left one in 5 of 10 runs).
/// Needs Vulkan (lavapipe): `bash scripts/setup.sh`.
#[test]
fn sigint_in_local_mode_leaves_no_temporary() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.png");
    let run = || {
        Command::new(env!("CARGO_BIN_EXE_illum"))
            .args(["render", &scene("default.toml"), "--mode", "local"])
            .args(["--width", "2048", "--height", "2048", "-o"])
            .arg(&out)
            .current_dir(dir.path())
            .env_remove("RUST_LOG")
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    // How long a whole run takes here; the interrupts then fall all over it, most in the write.
    let start = Instant::now();
    let whole = run().wait_with_output().unwrap();
    assert!(
        whole.status.success(),
        "the local renderer must run here: {}",
        String::from_utf8_lossy(&whole.stderr)
    );
    let t = start.elapsed();
    let mut outcomes = Vec::new();
    for f in [0.3, 0.45, 0.55, 0.65, 0.75, 0.85, 0.95] {
        std::fs::write(&out, b"the previous image").unwrap();
        let child = run();
        std::thread::sleep(t.mul_f64(f));
        sigint(&child);
        let o = child.wait_with_output().unwrap();
        let code = o.status.code();
        let old = std::fs::read(&out).unwrap() == b"the previous image";
        outcomes.push((f, code, old));
        assert!(
            code == Some(130) || code == Some(0),
            "at {f}: {:?} {}",
            o.status,
            String::from_utf8_lossy(&o.stderr)
        );
        if !old {
            let png = image::open(&out).expect("a whole new image");
            assert_eq!((png.width(), png.height()), (2048, 2048));
        }
        assert_eq!(entries(dir.path()), ["out.png"], "at {f} of {t:?}");
    }
    eprintln!("whole run {t:?}; (fraction, exit, old file kept): {outcomes:?}");
}
