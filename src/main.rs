//! The `illum` command line: parse arguments, call the library, report.

mod cli;

use std::process::ExitCode;

use clap::Parser;

/// Huge pages for large allocations: a quarter of a 1M-triangle BVH build was page faults.
#[global_allocator]
static ALLOC: illum::huge_pages::HugePageAlloc = illum::huge_pages::HugePageAlloc;

fn main() -> ExitCode {
    illum::heap_tuning::keep_freed_heap();
    restore_default_sigpipe();
    let args =
        cli::Cli::try_parse().unwrap_or_else(|e| cli::with_usage(e, std::env::args_os()).exit());
    let level = match (args.quiet, args.verbose) {
        (true, _) => "error",
        (false, 0) => "warn",
        (false, 1) => "info",
        (false, 2) => "debug",
        _ => "trace",
    };
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or(level))
        .format_timestamp(None)
        .init();
    match cli::run(args) {
        Ok(code) => code,
        Err(e) => {
            // A bad command-line value found after parsing: clap prints it with the usage
            // line and exits 2, as for the values it refuses itself.
            if let Some(usage) = e.downcast_ref::<clap::Error>() {
                usage.exit();
            }
            eprintln!("illum: error: {}", cli::error_message(&e));
            ExitCode::FAILURE
        }
    }
}

/// Rust starts programs with SIGPIPE ignored, so `illum presets | head -1` would panic in
/// `println!` once `head` exits. Like other command-line tools, end quietly instead. Outputs
/// never go to stdout (images are written to named files, atomically), so nothing is cut short.
fn restore_default_sigpipe() {
    #[cfg(target_os = "linux")]
    // SAFETY: called first thing in main, before any thread exists; SIG_DFL is a valid handler.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
