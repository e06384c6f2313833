//! The `illum` binary: exit codes, messages that name the file and field, outputs written whole.

#[path = "cli_support/mod.rs"]
mod cli_support;

use cli_support::{illum, scene, stderr, stdout};
use std::path::Path;
use std::process::{Command, Output};

#[test]
fn help_lists_the_subcommands_and_examples() {
    let dir = tempfile::tempdir().unwrap();
    let o = illum(&["--help"], dir.path());
    assert_eq!(o.status.code(), Some(0));
    for word in ["render", "info", "presets", "devices", "Examples:"] {
        assert!(stdout(&o).contains(word), "{word} missing from --help");
    }
}

#[test]
fn usage_errors_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let o = illum(
        &["render", &scene("default.toml"), "--msaa", "3"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("not 1, 4 or 8"), "{}", stderr(&o));
    let o = illum(&["render"], dir.path());
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn a_missing_scene_names_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let o = illum(&["render", "nowhere/missing.toml"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("nowhere/missing.toml"),
        "{}",
        stderr(&o)
    );
    // The operating system's reason, once (not repeated by the cause chain).
    assert_eq!(stderr(&o).matches("os error").count(), 1, "{}", stderr(&o));
    assert!(!dir.path().join("out").exists(), "nothing may be written");
}

#[test]
fn a_typo_names_file_line_column_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("typo.toml");
    std::fs::write(
        &file,
        "[[light]]\nposition = [0, 0, 1, 0]\ndifuse = [1, 1, 1]\n",
    )
    .unwrap();
    let o = illum(&["info", file.to_str().unwrap()], dir.path());
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.contains("typo.toml:3:1"), "{err}");
    assert!(err.contains("difuse"), "{err}");
}

/// With one of --width / --height, the other side keeps the scene's aspect ratio (rounded,
/// halves up); with both, the image is exactly as given.
#[test]
fn one_side_alone_keeps_the_scenes_aspect_ratio() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("wide.toml");
    std::fs::write(
        &file,
        "[[light]]\nposition = [0, 0, 1, 0]\n[render]\nwidth = 384\nheight = 256\n",
    )
    .unwrap();
    let cases: [(&[&str], (u32, u32)); 3] = [
        // 256 · 256 / 384 = 170.67.
        (&["--width", "256"], (256, 171)),
        // 64 · 384 / 256 = 96.
        (&["--height", "64"], (96, 64)),
        (&["--width", "50", "--height", "20"], (50, 20)),
    ];
    for (size, expected) in cases {
        let mut args = vec![file.to_str().unwrap(), "--mode", "global", "--spp", "1"];
        args.extend_from_slice(size);
        args.extend_from_slice(&["--no-progress", "-o", "out.png"]);
        let o = illum(&[&["render"], args.as_slice()].concat(), dir.path());
        assert_eq!(o.status.code(), Some(0), "{size:?}: {}", stderr(&o));
        let got = image::image_dimensions(dir.path().join("out.png")).unwrap();
        assert_eq!(got, expected, "{size:?}");
    }
}

#[test]
fn an_invalid_value_names_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("nan.toml");
    std::fs::write(
        &file,
        "[[light]]\nposition = [0, 0, 1, 0]\n[render]\nwidth = 0\n",
    )
    .unwrap();
    let o = illum(
        &["render", file.to_str().unwrap(), "--mode", "global"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("width"), "{}", stderr(&o));
    // An absurd size from the command line is caught by the same validation.
    let o = illum(
        &[
            "render",
            &scene("default.toml"),
            "--mode",
            "global",
            "--width",
            "100000",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--width"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("render.width"), "{}", stderr(&o));
}

#[test]
fn global_render_writes_png_and_exr_whole() {
    let dir = tempfile::tempdir().unwrap();
    for out in ["g.png", "g.exr"] {
        let o = illum(
            &[
                "render",
                &scene("cbox-point.toml"),
                "--mode",
                "global",
                "--width",
                "24",
                "--height",
                "16",
                "--spp",
                "2",
                "--no-progress",
                "-o",
                out,
            ],
            dir.path(),
        );
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert!(
            stdout(&o).contains(&format!("wrote {out}")),
            "{}",
            stdout(&o)
        );
        let img = illum::image::read_image(&dir.path().join(out), illum::image::Encoding::Linear)
            .unwrap();
        assert_eq!((img.color.width, img.color.height), (24, 16));
    }
    // Only the two outputs: no temporary files left behind.
    let mut names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["g.exr", "g.png"]);
}

/// `--distribute` reaches the tracer: pixels end with different sample counts around the mean,
/// and a count too small to share is refused with the option named.
#[test]
fn distribute_shares_samples_unevenly_and_refuses_one_sample() {
    let dir = tempfile::tempdir().unwrap();
    let cbox = scene("cbox-area.toml");
    let run = |spp: &str| {
        illum(
            &[
                "render",
                &cbox,
                "--mode",
                "global",
                "--width",
                "32",
                "--height",
                "32",
                "--spp",
                spp,
                "--distribute",
                "--no-progress",
                "-o",
                "d.exr",
            ],
            dir.path(),
        )
    };
    let o = run("16");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let img = illum::image::read_image(&dir.path().join("d.exr"), illum::image::Encoding::Linear)
        .unwrap();
    let samples = img
        .layers
        .iter()
        .find(|l| l.name == "samples")
        .expect("samples layer");
    let (lo, hi) = samples
        .data
        .iter()
        .fold((f32::MAX, 0.0f32), |(lo, hi), &n| (lo.min(n), hi.max(n)));
    let mean = samples.data.iter().sum::<f32>() / samples.data.len() as f32;
    assert!(
        lo >= 8.0 && hi > 16.0 && (mean - 16.0).abs() < 3.0,
        "{lo} {hi} {mean}"
    );
    let o = run("1");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("distribute"), "{}", stderr(&o));
}

#[test]
fn an_unknown_output_format_fails_before_rendering() {
    let dir = tempfile::tempdir().unwrap();
    let o = illum(
        &[
            "render",
            &scene("default.toml"),
            "--mode",
            "global",
            "-o",
            "x.jpg",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("x.jpg"), "{}", stderr(&o));
    assert!(!dir.path().join("x.jpg").exists());
}

#[test]
fn both_modes_write_suffixed_files() {
    let dir = tempfile::tempdir().unwrap();
    let o = illum(
        &[
            "render",
            &scene("default.toml"),
            "--width",
            "32",
            "--height",
            "32",
            "--spp",
            "1",
            "--no-progress",
            "-o",
            "d.png",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(dir.path().join("d-local.png").exists());
    assert!(dir.path().join("d-global.png").exists());
}

const NO_VULKAN_HINT: &str = "`bash scripts/setup.sh` installs lavapipe, or use --mode global";

/// `illum ARGS` on a machine where the Vulkan loader finds no driver.
fn illum_without_vulkan(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_illum"))
        .args(args)
        .current_dir(dir)
        .env_remove("RUST_LOG")
        // No driver manifest the loader can use: as on a machine without Vulkan.
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .output()
        .unwrap()
}

#[test]
fn no_vulkan_is_a_clear_error_with_the_hint_and_global_still_works() {
    let dir = tempfile::tempdir().unwrap();
    let default = scene("default.toml");
    let run = |mode: &str| {
        illum_without_vulkan(
            &[
                "render",
                &default,
                "--mode",
                mode,
                "--width",
                "16",
                "--height",
                "16",
                "--spp",
                "1",
                "--no-progress",
                "-o",
                &format!("{mode}.png"),
            ],
            dir.path(),
        )
    };
    let o = run("local");
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("no Vulkan"), "{}", stderr(&o));
    assert!(stderr(&o).contains(NO_VULKAN_HINT), "{}", stderr(&o));
    assert!(!dir.path().join("local.png").exists());
    let o = run("global");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(dir.path().join("global.png").exists());
    // Both: the global image is written, the local failure reported, and the status is 1.
    let o = run("both");
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains(NO_VULKAN_HINT), "{}", stderr(&o));
    assert!(dir.path().join("both-global.png").exists());
    assert!(!dir.path().join("both-local.png").exists());
    assert!(
        stdout(&o).contains("wrote both-global.png"),
        "{}",
        stdout(&o)
    );
}

/// With Vulkan present, a local-renderer error that installing a driver would not fix does not
/// tell the user to install one.
#[test]
fn other_local_errors_carry_no_install_hint() {
    let dir = tempfile::tempdir().unwrap();
    let default = scene("default.toml");
    let local = |extra: &[&str]| {
        let mut args = vec![
            "render",
            default.as_str(),
            "--mode",
            "local",
            "--width",
            "16",
            "--height",
            "16",
            "-o",
            "l.png",
        ];
        args.extend_from_slice(extra);
        illum(&args, dir.path())
    };
    let o = local(&["--device", "no-such-gpu"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("no-such-gpu"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("setup.sh"), "{}", stderr(&o));
    // lavapipe offers 1x and 4x only; a device with 8x renders instead.
    let o = local(&["--msaa", "8"]);
    if o.status.code() != Some(0) {
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        assert!(stderr(&o).contains("MSAA 8x"), "{}", stderr(&o));
        assert!(!stderr(&o).contains("setup.sh"), "{}", stderr(&o));
    }
}

#[test]
fn info_and_presets_print_the_scene_and_the_table() {
    let dir = tempfile::tempdir().unwrap();
    let o = illum(&["info", &scene("default.toml")], dir.path());
    assert_eq!(o.status.code(), Some(0));
    assert!(stdout(&o).contains("brass"));
    assert!(stdout(&o).contains("triangle_count"));
    // Brass reflects more than it receives (K_d + K_s = 1.7725 in red): info says so.
    assert!(
        stdout(&o).contains("object 'brass' front material: K_d + K_s = 1.7725 exceeds 1"),
        "{}",
        stdout(&o)
    );
    let o = illum(&["info", &scene("default.toml"), "--json"], dir.path());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["light_count"], 1);
    assert_eq!(v["spot_lights"], 0);
    let scaled = v["energy_scaled"].as_array().unwrap();
    let brass = scaled.iter().find(|n| n["object"] == "brass").unwrap();
    assert_eq!(brass["side"], "front");
    let scale = brass["scale"].as_f64().unwrap();
    assert!((scale - 1.0 / 1.772549).abs() < 1e-5, "{brass}");
    let o = illum(&["presets"], dir.path());
    assert_eq!(o.status.code(), Some(0));
    // The notes' table: brass 0.329412 0.223529 0.027451 / ... / 27.8974.
    let out = stdout(&o);
    let brass = out.lines().find(|l| l.starts_with("brass")).unwrap();
    for v in ["0.329412", "0.780392", "0.992157", "27.8974"] {
        assert!(brass.contains(v), "{brass}");
    }
    // --json prints each f32 as its shortest decimal (black plastic's diffuse is 0.01), not as
    // the f64 expansion 0.009999999776482582; and the output is JSON all the same.
    let o = illum(&["presets", "--json"], dir.path());
    let text = stdout(&o);
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["black-plastic"]["diffuse"][0].as_f64(), Some(0.01));
    assert!(!text.contains("0.00999999"), "{text}");
    let o = illum(&["info", &scene("default.toml"), "--json"], dir.path());
    let text = stdout(&o);
    assert!(!text.contains("999999"), "{text}");
}

/// `illum presets | head -1`: the reader goes away and illum ends without a panic message.
#[test]
fn a_closed_stdout_ends_quietly() {
    use std::io::Read;
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_illum"))
        .args(["info", &scene("default.toml")])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    child.wait().unwrap();
    assert!(!err.contains("panicked"), "{err}");
}

/// Runs `illum ARGS` and checks that it is a usage error: exit 2, clap's usage line for `sub`,
/// the message naming `names`, and nothing written.
fn assert_usage_error(sub: &str, args: &[&str], names: &str) {
    let dir = tempfile::tempdir().unwrap();
    let o = illum(args, dir.path());
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert!(
        err.contains(&format!("Usage: illum {sub}")),
        "{args:?}: {err}"
    );
    assert!(err.contains(names), "{args:?} should name {names}: {err}");
    assert!(
        std::fs::read_dir(dir.path()).unwrap().next().is_none(),
        "{args:?} wrote something"
    );
}

#[test]
fn bad_render_values_are_usage_errors() {
    let scene = scene("default.toml");
    let render = |extra: &[&str], names: &str| {
        let mut args = vec!["render", scene.as_str()];
        args.extend_from_slice(extra);
        assert_usage_error("render", &args, names);
    };
    // default.toml has no time budget or target error: spp 0 would never stop.
    render(&["--spp", "0"], "--spp 0");
    render(&["--mode", "global", "--spp", "0"], "--spp 0");
    render(&["--threads", "0"], "1..=4096");
    render(&["--threads", "4097"], "1..=4096");
    render(&["--threads", "100000"], "1..=4096");
    render(&["--max-depth", "0"], "--max-depth");
    render(&["--target-error", "nan"], "--target-error");
    render(&["--target-error", "0"], "--target-error");
    render(&["--clamp-fireflies", "0"], "--clamp-fireflies");
    render(&["--clamp-fireflies", "inf"], "--clamp-fireflies");
    render(&["--distribute", "--spp", "1"], "--distribute");
    render(
        &["--color-format", "rgba8", "--hdr"],
        "--color-format rgba8",
    );
    render(
        &["--color-format", "rgba16", "--hdr"],
        "--color-format rgba16",
    );
    render(&["--aov", "--msaa", "4"], "--aov needs --msaa 1");
    render(&["--width", "0"], "--width");
    render(&["--width", "16385"], "--width");
    render(&["--height", "16385"], "--height");
    render(
        &["--width", "16384", "--height", "8192"],
        "--width 16384 by --height 8192",
    );
    render(&["--adaptive", "nan"], "--adaptive");
    render(&["--adaptive", "0"], "--adaptive");
    render(&["--exposure", "nan"], "--exposure");
    render(&["--time", "0s"], "--time");
}

#[test]
fn bad_values_are_usage_errors_in_every_subcommand() {
    let scene = scene("default.toml");
    let s = scene.as_str();
    for (args, names) in [
        (vec!["--threads", "0"], "--threads"),
        (vec!["--max-depth", "0"], "--max-depth"),
        (vec!["--spp", "0"], "--spp"),
        (vec!["--target-error", "nan"], "--target-error"),
        (vec!["--width", "16385"], "--width"),
    ] {
        let mut all = vec!["compare", s, "-o", "cmp"];
        all.extend(args);
        assert_usage_error("compare", &all, names);
    }
    for (args, names) in [
        (vec!["--threads", "0"], "--threads"),
        (vec!["--max-spp", "0"], "--max-spp"),
        (vec!["--reference-spp", "0"], "--reference-spp"),
        (vec!["--tessellation", "1,nan"], "--tessellation"),
        (vec!["--width", "0"], "--width"),
        (vec!["--time", "0s"], "--time"),
    ] {
        let mut all = vec!["bench", s, "-o", "b"];
        all.extend(args);
        assert_usage_error("bench", &all, names);
    }
    for (args, names) in [
        (vec!["--threshold", "nan"], "--threshold"),
        (vec!["--threshold", "-1"], "--threshold"),
        (vec!["--width", "16385"], "--width"),
        (vec!["--mode", "global", "--spp", "0"], "--spp 0"),
        (vec!["--statistical"], "--statistical"),
    ] {
        let mut all = vec!["check", s, "--reference", "ref.png"];
        all.extend(args);
        assert_usage_error("check", &all, names);
    }
}

/// spp 0 means "no limit": fine with any other way to stop, from the command line or the scene.
#[test]
fn spp_0_renders_with_a_time_budget_or_a_target_error() {
    let dir = tempfile::tempdir().unwrap();
    let budget = dir.path().join("budget.toml");
    std::fs::write(
        &budget,
        "[[light]]\nposition = [0, 0, 1, 0]\n[[object]]\nmesh = { kind = \"sphere\" }\n\
         [render]\ntime_budget = 0.2\n",
    )
    .unwrap();
    let default = scene("default.toml");
    for (file, extra) in [
        (default.as_str(), vec!["--time", "200ms"]),
        (default.as_str(), vec!["--target-error", "0.5"]),
        (budget.to_str().unwrap(), vec![]),
    ] {
        let mut args = vec![
            "render",
            file,
            "--mode",
            "global",
            "--spp",
            "0",
            "--width",
            "8",
            "--height",
            "8",
            "--no-progress",
            "-o",
            "s.png",
        ];
        args.extend(extra);
        let o = illum(&args, dir.path());
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
        assert!(dir.path().join("s.png").exists());
        std::fs::remove_file(dir.path().join("s.png")).unwrap();
    }
}

/// The case: 8192² at MSAA 4 in RGBA32F is a 4 GiB multisampled image, more than
/// lavapipe allocates at once. The error says how much was asked for and what the device
/// allows, before anything is allocated, and does not suggest installing Vulkan.
#[test]
fn an_image_too_big_for_the_device_says_how_much_it_needs() {
    let dir = tempfile::tempdir().unwrap();
    let o = illum(
        &[
            "render",
            &scene("default.toml"),
            "--mode",
            "local",
            "--width",
            "8192",
            "--height",
            "8192",
            "--msaa",
            "4",
            "-o",
            "big.exr",
        ],
        dir.path(),
    );
    let err = stderr(&o);
    let device = illum::raster::Renderer::new(&illum::raster::RasterOptions::default())
        .expect("a Vulkan device")
        .device()
        .name
        .clone();
    if device.contains("llvmpipe") || o.status.code() != Some(0) {
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(err.contains("4 GiB (4294967296 bytes)"), "{err}");
        assert!(err.contains("maxMemoryAllocationSize"), "{err}");
        assert!(!err.contains("setup.sh"), "{err}");
        assert!(!dir.path().join("big.exr").exists());
    }
}

/// Every option that takes its value from the scene says what that is, and `check --metric`
/// lists the metrics.
#[test]
fn help_shows_every_default_and_the_metric_values() {
    let dir = tempfile::tempdir().unwrap();
    let help = |sub: &str| {
        let o = illum(&[sub, "--help"], dir.path());
        assert_eq!(o.status.code(), Some(0), "{sub} --help");
        // One line per option, whatever the terminal: clap wraps the text.
        stdout(&o).split_whitespace().collect::<Vec<_>>().join(" ")
    };
    let render = help("render");
    for default in [
        "[default: the scene's `spp`, 64 unless it says]",
        "[default: the scene's `max_depth`, 8 unless it says]",
        "[default: the scene's `seed`, 0 unless it says]",
        "[default: the scene's `shading`, gouraud unless it says]",
        "[default: both]",
        "[default: 1]",
    ] {
        assert!(
            render.contains(default),
            "render --help lacks {default}:\n{render}"
        );
    }
    let check = help("check");
    assert!(
        check.contains("[possible values: flip-mean, flip-p99, rmse, relmse]"),
        "{check}"
    );
    assert!(
        check.contains("[default: the scene's `spp`, 64 unless it says]"),
        "{check}"
    );
    let compare = help("compare");
    assert!(
        compare.contains("[default: the scene's `max_depth`, 8 unless it says]"),
        "{compare}"
    );
    // A metric that does not exist is a usage error naming the values.
    let o = illum(
        &[
            "check",
            "x.toml",
            "--reference",
            "r.png",
            "--metric",
            "psnr",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("flip-mean"), "{}", stderr(&o));
}

/// -v and -q are global options: under their own heading, once, in every subcommand's help.
#[test]
fn verbose_and_quiet_are_listed_once_as_global_options() {
    let dir = tempfile::tempdir().unwrap();
    for sub in ["render", "check", "compare", "bench", "info", "merge"] {
        let o = illum(&[sub, "--help"], dir.path());
        let text = stdout(&o);
        let (_, global) = text
            .split_once("Global options:")
            .unwrap_or_else(|| panic!("{sub} --help has no `Global options:` heading:\n{text}"));
        // The section ends at the next heading (a line that starts in column 0).
        let end = global
            .lines()
            .skip(1)
            .position(|l| !l.is_empty() && !l.starts_with(' '))
            .map_or(global.len(), |n| {
                global.lines().take(n + 1).map(|l| l.len() + 1).sum()
            });
        let global = &global[..end.min(global.len())];
        assert!(
            global.contains("--verbose") && global.contains("--quiet"),
            "{sub}: {global}"
        );
        assert_eq!(text.matches("--verbose").count(), 1, "{sub}");
        assert_eq!(text.matches("--quiet").count(), 1, "{sub}");
    }
}
