//! Shared helpers for the tests that run the `illum` binary: run it in a folder, read its
//! output, and name the gallery's scene files.
#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output};

/// Runs `illum ARGS` in `dir` with `RUST_LOG` unset, and waits for it.
pub fn illum(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_illum"))
        .args(args)
        .current_dir(dir)
        .env_remove("RUST_LOG")
        .output()
        .expect("run illum")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The path of `scenes/NAME`, as an argument.
pub fn scene(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name)
        .to_string_lossy()
        .into_owned()
}
