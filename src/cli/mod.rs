//! Argument definitions and dispatch for the `illum` binary.

mod args;
mod bench;
mod check;
mod compare;
mod info;
mod interrupt;
mod render;

use std::process::ExitCode;

pub use args::Cli;
use args::Command;

pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    // Every command may write; Ctrl-C must never leave a temporary file behind.
    interrupt::install();
    match cli.command {
        None => render::default_scene(cli.quiet),
        Some(Command::Render(args)) => render::render(&args, cli.quiet),
        Some(Command::Info { scene, json }) => info::info(&scene, json),
        Some(Command::Presets { json }) => info::presets(json),
        Some(Command::Devices) => info::devices(),
        Some(Command::Compare(args)) => compare::compare(&args, cli.quiet),
        Some(Command::Bench(args)) => bench::bench(&args, cli.quiet),
        Some(Command::Check(args)) => check::check(&args, cli.quiet),
    }
}
