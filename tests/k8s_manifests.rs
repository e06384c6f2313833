//! The Kubernetes manifests in `scripts/k8s/` (no cluster here): each parses as YAML, its
//! Indexed Job's shell line, expanded by `sh` for the first and the last
//! `JOB_COMPLETION_INDEX`, is a command line `illum` accepts, and the numbers agree (`--tile
//! I/N` with N = completions, one frame a pod for the scene's whole animation, the merge reads
//! what the shards write).

mod cli_support;

use std::path::Path;
use std::process::Command;

use cli_support::{illum, scene, stderr, stdout};
use yaml_rust2::{Yaml, YamlLoader};

fn documents(name: &str) -> Vec<Yaml> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scripts/k8s")
        .join(name);
    let text = std::fs::read_to_string(&path).unwrap();
    YamlLoader::load_from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The job's one container's `sh -c` line.
fn shell_line(job: &Yaml) -> String {
    let container = &job["spec"]["template"]["spec"]["containers"][0];
    let command: Vec<&str> = container["command"]
        .as_vec()
        .expect("command")
        .iter()
        .map(|c| c.as_str().unwrap())
        .collect();
    assert_eq!(command, ["sh", "-c"]);
    container["args"][0].as_str().expect("args[0]").to_owned()
}

/// `line`'s argv after `illum`, as `sh` expands it with JOB_COMPLETION_INDEX = `index`.
fn expand(line: &str, index: i64) -> Vec<String> {
    let script = format!("illum() {{ printf '%s\\0' \"$@\"; }}; {line}");
    let out = Command::new("sh")
        .args(["-c", &script])
        .env("JOB_COMPLETION_INDEX", index.to_string())
        .output()
        .unwrap();
    assert!(out.status.success(), "sh: {}", stderr(&out));
    String::from_utf8(out.stdout)
        .unwrap()
        .split_terminator('\0')
        .map(String::from)
        .collect()
}

/// Runs illum's own parser over `argv`: with `--help` last, every option before it is parsed
/// and its value checked (an unknown option or a bad value fails), and nothing renders.
fn accepted(argv: &[String]) {
    let mut args: Vec<&str> = argv.iter().map(String::as_str).collect();
    args.push("--help");
    let dir = tempfile::tempdir().unwrap();
    let out = illum(&args, dir.path());
    assert!(out.status.success(), "illum {argv:?}: {}", stderr(&out));
    assert!(
        stdout(&out).contains(&format!("Usage: illum {}", argv[0])),
        "{}",
        stdout(&out)
    );
}

fn value_after<'a>(argv: &'a [String], flag: &str) -> &'a str {
    let i = argv
        .iter()
        .position(|a| a == flag)
        .unwrap_or_else(|| panic!("{flag} in {argv:?}"));
    &argv[i + 1]
}

#[test]
fn the_sharded_render_and_its_merge_are_illum_command_lines() {
    let docs = documents("render-indexed-job.yaml");
    assert_eq!(docs.len(), 2, "the shards' Job and the merge Job");
    let shards = &docs[0];
    assert_eq!(shards["kind"].as_str(), Some("Job"));
    assert_eq!(shards["spec"]["completionMode"].as_str(), Some("Indexed"));
    let n = shards["spec"]["completions"].as_i64().unwrap();
    let line = shell_line(shards);
    for index in [0, n - 1] {
        let argv = expand(&line, index);
        assert_eq!(argv[0], "render");
        accepted(&argv);
        assert_eq!(value_after(&argv, "--tile"), format!("{index}/{n}"));
        assert_eq!(value_after(&argv, "-o"), format!("/parts/part-{index}.exr"));
    }
    let merge = &docs[1];
    assert_eq!(merge["metadata"]["name"].as_str(), Some("illum-merge"));
    let argv = expand(&shell_line(merge), 0);
    assert_eq!(argv[..2], ["merge", "/parts/part-*.exr"]);
    accepted(&argv);
    let wait = merge["spec"]["template"]["spec"]["initContainers"][0]["args"][0]
        .as_str()
        .unwrap();
    assert!(
        wait.contains(&format!("-ge {n}")),
        "the merge waits for all {n} parts: {wait}"
    );
}

#[test]
fn the_frames_job_renders_one_frame_a_pod_of_the_whole_animation() {
    let docs = documents("frames-indexed-job.yaml");
    let job = &docs[0];
    assert_eq!(job["spec"]["completionMode"].as_str(), Some("Indexed"));
    let n = job["spec"]["completions"].as_i64().unwrap();
    let line = shell_line(job);
    let turntable = illum::scene::load_scene(Path::new(&scene("turntable.toml"))).unwrap();
    let animation = turntable.animation.unwrap();
    assert_eq!(i64::from(animation.frame_count), n, "one pod a frame");
    for index in [0, n - 1] {
        let argv = expand(&line, index);
        accepted(&argv);
        assert_eq!(
            value_after(&argv, "--frames"),
            format!("{index}..{}", index + 1)
        );
        assert!(argv[1].ends_with("/turntable.toml"), "{argv:?}");
    }
}
