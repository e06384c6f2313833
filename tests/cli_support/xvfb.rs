//! An Xvfb server for the tests that open windows (`illum view`): CI has no display, so each
//! test starts its own on a display number no other test binary uses.

use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

/// An Xvfb server on a display number of its own, stopped on drop.
pub struct Xvfb {
    child: Child,
    /// The `DISPLAY` value for clients.
    pub display: String,
}

impl Xvfb {
    pub fn start() -> Xvfb {
        // Display numbers by process id, so parallel test binaries do not collide, and by a
        // counter, so the tests of this binary (threads of one process) do not either.
        static NEXT: AtomicU32 = AtomicU32::new(0);
        let base = 200 + (std::process::id() % 500) * 8;
        for _ in 0..40 {
            let n = base + NEXT.fetch_add(1, Ordering::Relaxed);
            let socket = PathBuf::from(format!("/tmp/.X11-unix/X{n}"));
            let lock = PathBuf::from(format!("/tmp/.X{n}-lock"));
            if socket.exists() || lock.exists() {
                continue;
            }
            let child = Command::new("Xvfb")
                .args([
                    &format!(":{n}"),
                    "-screen",
                    "0",
                    "640x480x24",
                    "-nolisten",
                    "tcp",
                ])
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .unwrap_or_else(|e| {
                    panic!("cannot start Xvfb ({e}): `bash scripts/setup.sh` installs xvfb")
                });
            let mut server = Xvfb {
                child,
                display: format!(":{n}"),
            };
            let deadline = Instant::now() + Duration::from_secs(20);
            while Instant::now() < deadline {
                if let Ok(Some(_)) = server.child.try_wait() {
                    break; // lost a race for this number: try the next
                }
                if socket.exists() {
                    // Ours only if our server still runs (not another one's socket).
                    std::thread::sleep(Duration::from_millis(50));
                    if let Ok(None) = server.child.try_wait() {
                        return server;
                    }
                    break;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            let _ = server.child.kill();
        }
        panic!("could not start Xvfb on any display number from {base}");
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
