//! Argument definitions and dispatch for the `illum` binary.

mod args;
mod bench;
mod check;
mod check_suite;
mod choices;
mod compare;
mod display;
mod frames;
mod info;
mod interrupt;
mod output;
mod render;
mod render_flags;
mod render_manifest;
mod scene_flags;
mod shard;
mod values;
mod view;

use std::process::ExitCode;

pub use args::Cli;
use args::Command;
pub use values::with_usage;

/// What a user can do about a missing Vulkan loader or device; said only then.
const NO_VULKAN_HINT: &str = "`bash scripts/setup.sh` installs lavapipe, or use --mode global";

pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    // Every command may write; Ctrl-C must never leave a temporary file behind.
    interrupt::install();
    if cli.command.is_some() && !cli.set.set.is_empty() {
        return Err(values::usage_error(
            None,
            clap::error::ErrorKind::ArgumentConflict,
            "--set before a subcommand applies to `illum` alone: put it after the subcommand \
             (illum render SCENE --set PATH=VALUE)",
        )
        .into());
    }
    match cli.command {
        None => render::default_scene(&cli.set, cli.quiet),
        Some(Command::Render(args)) => render::render(&args, cli.quiet),
        Some(Command::Info { scene, set, json }) => info::info(&scene, &set, json),
        Some(Command::Presets { json }) => info::presets(json),
        Some(Command::Devices) => info::devices(),
        Some(Command::Compare(args)) => compare::compare(&args, cli.quiet),
        Some(Command::Bench(args)) => bench::bench(&args, cli.quiet),
        Some(Command::Check(args)) => check::check(&args, cli.quiet),
        Some(Command::Merge(args)) => shard::merge(&args, cli.quiet),
        Some(Command::View(args)) => view::view(&args),
    }
}

/// True when `e` comes from a machine without any Vulkan loader or device.
pub fn vulkan_unavailable(e: &anyhow::Error) -> bool {
    e.chain().any(|cause| {
        cause
            .downcast_ref::<illum::raster::RasterError>()
            .is_some_and(|r| r.is_unavailable())
    })
}

/// The error and its causes, `: `-separated, leaving out a cause whose text the message already
/// holds (the library's errors name their source in their own message, as users read them
/// without anyhow). When the cause is that this machine has no Vulkan at all, the message ends
/// with what to do about it; other renderer errors (memory, options, validation) do not.
pub fn error_message(e: &anyhow::Error) -> String {
    let mut message = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if message.contains(&text) {
            continue;
        }
        if !message.is_empty() {
            message.push_str(": ");
        }
        message.push_str(&text);
    }
    if vulkan_unavailable(e) {
        message.push_str("; ");
        message.push_str(NO_VULKAN_HINT);
    }
    message
}
