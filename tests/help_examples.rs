//! Every example in `illum --help`, in each subcommand's `--help` and in README.md's ```sh
//! blocks runs and succeeds, and no help line is wider than 80 columns (so clap never wraps an
//! example in the middle of a command).
//!
//! An example is a line that starts with `illum` (a `\` at its end continues it on the next
//! line). All of them run one after another in one temporary directory that links `scenes/`
//! and `tests/` of the repository (the files the examples name), so that a later example may
//! use an earlier one's output (`illum merge` of the shards rendered before it). The command
//! runs as written, split as a POSIX shell splits it, with two additions:
//! - to keep the suite fast on 2 cores, a command that loads a scene gets
//!   `--set render.width=32 --set render.height=32 --set render.spp=4` appended; the
//!   example's own `--width`, `--height`, `--spp` (and `check`'s reference size) still win;
//! - `illum view` gets `--script` with a script that quits at once, and runs under an Xvfb
//!   server this test starts (`bash scripts/setup.sh` installs it).

#[path = "cli_support/xvfb.rs"]
mod xvfb;

use std::path::Path;
use std::process::Command;

/// The appended size and sample count (see the module comment).
const SMALL: [&str; 6] = [
    "--set",
    "render.width=32",
    "--set",
    "render.height=32",
    "--set",
    "render.spp=4",
];

/// Subcommands that load a scene and so take [`SMALL`]; `None` is `illum` alone.
const LOADS_A_SCENE: [&str; 6] = ["render", "compare", "check", "bench", "info", "view"];

fn illum() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_illum"));
    c.env_remove("RUST_LOG").env("COLUMNS", "80");
    c
}

fn help(sub: Option<&str>) -> String {
    let mut c = illum();
    c.args(sub).arg("--help");
    let o = c.output().unwrap();
    assert!(o.status.success(), "{sub:?} --help failed");
    String::from_utf8(o.stdout).unwrap()
}

/// The subcommands `illum --help` lists.
fn subcommands() -> Vec<String> {
    let text = help(None);
    let list = text
        .split("Commands:\n")
        .nth(1)
        .expect("`illum --help` lists its commands");
    // A name is indented by two spaces; deeper lines continue a wrapped description.
    list.lines()
        .take_while(|l| !l.trim().is_empty())
        .filter(|l| !l.starts_with("   "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|name| *name != "help")
        .map(str::to_owned)
        .collect()
}

/// The lines of `text` that start with `illum`, with `\` continuations joined.
fn example_lines(text: &str) -> Vec<String> {
    let mut examples = Vec::new();
    let mut lines = text.lines().map(str::trim);
    while let Some(line) = lines.next() {
        if !(line == "illum" || line.starts_with("illum ")) {
            continue;
        }
        let mut command = line.to_owned();
        while command.ends_with('\\') {
            command.pop();
            command.push(' ');
            command.push_str(lines.next().expect("a `\\` continues on the next line"));
        }
        examples.push(command);
    }
    examples
}

/// README.md's ```sh blocks.
fn readme_blocks() -> String {
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    let mut blocks = String::new();
    let mut inside = false;
    for line in text.lines() {
        match line.trim() {
            "```sh" => inside = true,
            "```" => inside = false,
            _ if inside => {
                blocks.push_str(line);
                blocks.push('\n');
            }
            _ => {}
        }
    }
    blocks
}

#[test]
fn no_help_line_is_wider_than_80_columns() {
    let mut subs: Vec<Option<String>> = vec![None];
    subs.extend(subcommands().into_iter().map(Some));
    for sub in &subs {
        for line in help(sub.as_deref()).lines() {
            assert!(
                line.chars().count() <= 80,
                "`illum {} --help` has a line of {} columns:\n{line}",
                sub.as_deref().unwrap_or(""),
                line.chars().count()
            );
        }
    }
}

#[test]
fn every_example_in_the_help_and_the_readme_runs() {
    let mut examples: Vec<(String, String)> = Vec::new();
    let mut add = |source: &str, text: &str| {
        for e in example_lines(text) {
            if !examples.iter().any(|(_, seen)| *seen == e) {
                examples.push((source.to_owned(), e));
            }
        }
    };
    add("illum --help", &help(None));
    let subs = subcommands();
    for sub in &subs {
        add(&format!("illum {sub} --help"), &help(Some(sub)));
    }
    add("README.md", &readme_blocks());
    for sub in [
        "render", "compare", "check", "bench", "merge", "info", "view",
    ] {
        assert!(
            examples
                .iter()
                .any(|(_, e)| e.starts_with(&format!("illum {sub} "))),
            "no example of `illum {sub}`"
        );
    }

    let dir = tempfile::tempdir().unwrap();
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    for linked in ["scenes", "tests"] {
        std::os::unix::fs::symlink(repo.join(linked), dir.path().join(linked)).unwrap();
    }
    std::fs::write(dir.path().join("quit.toml"), "[[event]]\ndo = \"quit\"\n").unwrap();
    let mut display = None;
    for (source, example) in &examples {
        let words = shlex::split(example)
            .unwrap_or_else(|| panic!("{source}: `{example}` does not split as a shell would"));
        let sub = words
            .get(1)
            .filter(|w| subs.contains(*w))
            .map(String::as_str);
        let mut c = illum();
        c.current_dir(dir.path()).args(&words[1..]);
        if sub.is_none_or(|s| LOADS_A_SCENE.contains(&s)) {
            c.args(SMALL);
        }
        if sub == Some("view") {
            let x = display.get_or_insert_with(xvfb::Xvfb::start);
            c.args(["--script", "quit.toml"])
                .env("DISPLAY", &x.display)
                .env_remove("WAYLAND_DISPLAY");
        }
        let start = std::time::Instant::now();
        let o = c.output().unwrap();
        eprintln!("{:5.1} s  {example}", start.elapsed().as_secs_f64());
        assert!(
            o.status.success(),
            "{source}: `{example}` failed ({}):\n{}",
            o.status,
            String::from_utf8_lossy(&o.stderr)
        );
    }
}
