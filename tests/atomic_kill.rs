//! A process killed in the middle of writing an image never leaves a truncated target: the target
//! keeps its old contents and only a hidden `.illum-*.tmp` may remain (SIGKILL runs no cleanup).

use std::io::Write;
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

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
            .all(|n| n.starts_with(".illum-") && n.ends_with(".tmp")),
        "{leftovers:?}"
    );
}
