//! What a path-traced render tells the user while and after it runs: a bar that moves with
//! each tile (not only at pass ends) and shows an ETA, and a summary that says in words why it
//! stopped and prints whole spp counts as integers.

#[path = "cli_support/mod.rs"]
mod cli_support;

use cli_support::{illum, scene};
use std::process::Command;

fn summary(extra: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene("default.toml");
    let mut args = vec![
        "render", &scene, "--mode", "global", "--width", "24", "--height", "16", "-o", "x.png",
    ];
    args.extend_from_slice(extra);
    let o = illum(&args, dir.path());
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{err}");
    err
}

#[test]
fn the_summary_says_why_it_stopped_in_words() {
    let s = summary(&["--spp", "4"]);
    assert!(s.contains("global: 4 spp in "), "{s}");
    assert!(s.contains("stopped: reached 4 spp"), "{s}");
    let s = summary(&["--spp", "0", "--time", "0.3s"]);
    assert!(s.contains("stopped: time budget"), "{s}");
    let s = summary(&["--spp", "0", "--target-error", "0.5"]);
    assert!(s.contains("stopped: target error"), "{s}");
    // An uneven share of samples: the mean with one decimal, and the range.
    let s = summary(&["--spp", "8", "--distribute"]);
    assert!(s.contains(" spp (min 4, max "), "{s}");
}

/// Percentages the bar showed, read from a terminal session's transcript.
fn percentages(transcript: &str) -> Vec<u32> {
    transcript
        .split(|c: char| !(c.is_ascii_digit() || c == '%'))
        .filter_map(|w| w.strip_suffix('%')?.parse().ok())
        .collect()
}

/// On a terminal (a pseudo-terminal from util-linux's `script`) the bar reaches values between
/// the pass ends (8, 16, 32 of 64 spp: 12 %, 25 %, 50 %), so it moves per tile, and it has an ETA.
#[test]
fn on_a_terminal_the_bar_moves_between_pass_ends_with_an_eta() {
    let dir = tempfile::tempdir().unwrap();
    // Large enough that the render lasts well over a second: the bar redraws a few times a
    // second, and a render of a fraction of one may be drawn only at its pass ends.
    let command = format!(
        "'{}' render '{}' --mode global --spp 64 --width 320 --height 240 -o x.png",
        env!("CARGO_BIN_EXE_illum"),
        scene("default.toml")
    );
    let o = Command::new("script")
        .args(["-q", "-e", "-c", &command, "/dev/null"])
        .current_dir(dir.path())
        .env_remove("RUST_LOG")
        .output()
        .expect("script (util-linux) runs the render on a pseudo-terminal");
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{text}");
    assert!(text.contains("ETA"), "{text}");
    let between: Vec<u32> = percentages(&text)
        .into_iter()
        .filter(|p| ![0, 12, 25, 50, 100].contains(p))
        .collect();
    assert!(
        !between.is_empty(),
        "the bar only showed pass ends:\n{text}"
    );
    // The summary starts on a line of its own, not after the bar's text.
    let line = text.lines().rfind(|l| l.contains("global: 64 spp in"));
    let line = line.unwrap_or_else(|| panic!("no summary in:\n{text}"));
    let shown = visible(line.rsplit('\r').next().unwrap_or(line));
    assert!(
        shown.starts_with("global:"),
        "summary drawn onto the bar: {line:?}"
    );
}

/// A line without its ANSI escape sequences (ESC [ ... letter).
fn visible(line: &str) -> String {
    let mut out = String::new();
    let mut chars = line.chars();
    while let Some(c) = chars.next() {
        if c == '\u{1b}' {
            for d in chars.by_ref() {
                if d.is_ascii_alphabetic() {
                    break;
                }
            }
        } else {
            out.push(c);
        }
    }
    out
}
