//! Ctrl-C, for every command: while a path-traced render listens ([`listen`]) the first Ctrl-C
//! stops it, and it writes what it has rendered; any other Ctrl-C (a second one, or one while
//! nothing listens: loading, a local render, writing) aborts at once: the temporaries of writes
//! under way are deleted, no output is replaced, and the exit status is 130.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

/// The flag of the render that listens now, if any.
static LISTENER: Mutex<Option<Arc<AtomicBool>>> = Mutex::new(None);

/// Set by the first Ctrl-C that stopped a render: a batch renders nothing after it.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// The exit status of a process ended by SIGINT (128 + 2), as shells report it.
pub const EXIT_INTERRUPTED: i32 = 130;

/// Installs the handler; once per process.
pub fn install() {
    if let Err(e) = ctrlc::set_handler(on_interrupt) {
        log::debug!("no Ctrl-C handler: {e}");
    }
}

fn on_interrupt() {
    let listener = LISTENER
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
        .take();
    match listener {
        Some(flag) => {
            flag.store(true, Ordering::Relaxed);
            INTERRUPTED.store(true, Ordering::Relaxed);
            eprintln!("\nillum: interrupted: writing what has been rendered (Ctrl-C again aborts)");
        }
        None => abort(),
    }
}

/// Deletes the temporaries of writes under way, keeps every existing output, and exits 130.
pub fn abort() -> ! {
    illum::image::discard_pending_writes();
    eprintln!("\nillum: interrupted: aborted, no file written");
    // `_exit`, not `exit`: other threads may be inside the Vulkan driver, whose exit-time
    // destructors would then crash (lavapipe does: SIGSEGV). Nothing is left to flush.
    #[cfg(target_os = "linux")]
    // SAFETY: _exit ends the process at once; no Rust state is touched afterwards.
    unsafe {
        libc::_exit(EXIT_INTERRUPTED)
    }
    #[cfg(not(target_os = "linux"))]
    std::process::exit(EXIT_INTERRUPTED)
}

/// Whether a Ctrl-C has stopped a render of this process.
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::Relaxed)
}

/// While the returned guard lives, the first Ctrl-C sets its flag instead of aborting.
pub fn listen() -> Listening {
    let flag = Arc::new(AtomicBool::new(false));
    *LISTENER
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner()) = Some(flag.clone());
    Listening(flag)
}

pub struct Listening(Arc<AtomicBool>);

impl Listening {
    pub fn flag(&self) -> Arc<AtomicBool> {
        self.0.clone()
    }
}

impl Drop for Listening {
    fn drop(&mut self) {
        let mut l = LISTENER
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        if l.as_ref().is_some_and(|f| Arc::ptr_eq(f, &self.0)) {
            *l = None;
        }
    }
}
