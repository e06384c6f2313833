//! The Slurm pattern for real: a single-node Slurm (munged, slurmctld, slurmd on localhost,
//! started by `scripts/slurm/local-cluster.sh` in a temporary folder, as root), an 8-shard job
//! array submitted by `scripts/slurm/render.sh` and the merge job that depends on it: the
//! merged image equals the one-machine render bit for bit. Then an animation as a job array
//! (`scripts/slurm/frames.sh`, one task a frame): each frame is the image of that frame
//! rendered alone. Without Slurm (or not as root) the test says so and passes, except in CI
//! (env `CI` set), where it fails.

mod cli_support;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use cli_support::{illum, scene, stderr};
use illum::image::read_exr;

fn script(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scripts/slurm")
        .join(name)
}

/// Stops the cluster's daemons however the test ends.
struct Cluster(PathBuf);

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = Command::new("bash")
            .arg(script("local-cluster.sh"))
            .args(["stop".as_ref(), self.0.as_os_str()])
            .status();
    }
}

/// Waits until `job` has left the queue; fails at once when it never can run (a job it
/// depends on failed), or after 50 s, with the jobs' logs.
fn wait_until_done(job: &str, conf: &Path, logs: &dyn Fn() -> String) {
    let deadline = Instant::now() + Duration::from_secs(50);
    loop {
        let queue = Command::new("squeue")
            .args(["-h", "-j", job, "-o", "%T %r"])
            .env("SLURM_CONF", conf)
            .output()
            .unwrap();
        let state = String::from_utf8_lossy(&queue.stdout).trim().to_string();
        if state.is_empty() {
            return; // the job (every task of an array) has left the queue
        }
        assert!(
            !state.contains("DependencyNeverSatisfied"),
            "a shard failed: {}",
            logs()
        );
        assert!(
            Instant::now() < deadline,
            "jobs still queued ({state}): {}",
            logs()
        );
        std::thread::sleep(Duration::from_millis(250));
    }
}

/// The `.log` files in `dir`, joined.
fn logs_in(dir: &Path) -> String {
    std::fs::read_dir(dir)
        .map(|r| {
            r.flatten()
                .filter(|e| e.path().extension().is_some_and(|x| x == "log"))
                .map(|e| std::fs::read_to_string(e.path()).unwrap_or_default())
                .collect::<Vec<_>>()
                .join("\n")
        })
        .unwrap_or_default()
}

fn unavailable(why: String) {
    if std::env::var_os("CI").is_some() {
        panic!("Slurm must run in CI: {why} (scripts/setup.sh installs slurm-wlm and munge)");
    }
    eprintln!("skipping the Slurm test outside CI: {why}");
}

#[test]
fn an_8_shard_slurm_array_merges_to_the_one_machine_image() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let is_root = Command::new("id")
        .arg("-u")
        .output()
        .map(|o| o.stdout == b"0\n");
    if is_root.as_ref().map_or(true, |r| !r) {
        return unavailable("the single-node cluster runs as root (SlurmUser=root)".into());
    }
    let cluster_dir = d.join("cluster");
    let start = Command::new("bash")
        .arg(script("local-cluster.sh"))
        .args(["start".as_ref(), cluster_dir.as_os_str()])
        .output();
    let _cluster = Cluster(cluster_dir.clone());
    match &start {
        Ok(o) if o.status.success() => {}
        Ok(o) => return unavailable(format!("it did not start: {}", stderr(o))),
        Err(e) => return unavailable(format!("bash: {e}")),
    }
    let conf = cluster_dir.join("slurm.conf");
    let file = scene("cbox-area.toml");
    let size = ["--width", "24", "--height", "16"];
    let one = d.join("one.exr");
    let mut args = vec![
        "render", &file, "--mode", "global", "--spp", "64", "-q", "-o",
    ];
    args.push(one.to_str().unwrap());
    args.extend(size);
    let out = illum(&args, d);
    assert!(out.status.success(), "{}", stderr(&out));

    let merged = d.join("out/merged.exr");
    let submit = Command::new("bash")
        .arg(script("render.sh"))
        .args([file.as_str(), "64", "8", merged.to_str().unwrap()])
        .args(size)
        .env("SLURM_CONF", &conf)
        .env("ILLUM", env!("CARGO_BIN_EXE_illum"))
        .current_dir(d)
        .output()
        .unwrap();
    assert!(submit.status.success(), "render.sh: {}", stderr(&submit));
    let ids = String::from_utf8_lossy(&submit.stdout).into_owned();
    let merge_job = ids
        .split_whitespace()
        .nth(1)
        .expect("two job ids")
        .to_string();

    let parts = d.join("out/merged.exr.parts");
    let logs = || logs_in(&parts);
    wait_until_done(&merge_job, &conf, &logs);
    assert!(merged.exists(), "the merge job wrote nothing: {}", logs());
    for i in 0..8 {
        assert!(parts.join(format!("part-{i}.exr")).exists(), "part {i}");
    }
    let (a, b) = (read_exr(&one).unwrap(), read_exr(&merged).unwrap());
    let bits = |v: Vec<f32>| v.into_iter().map(f32::to_bits).collect::<Vec<_>>();
    let colour = |r: &illum::image::Rendered| {
        bits(r.color.pixels.iter().flat_map(|p| p.to_array()).collect())
    };
    assert_eq!(colour(&a), colour(&b));
    assert_eq!(a.layers.len(), b.layers.len());
    for (x, y) in a.layers.iter().zip(&b.layers) {
        assert_eq!(
            bits(x.data.clone()),
            bits(y.data.clone()),
            "layer {}",
            x.name
        );
    }

    // An animation as a job array, one task a frame: frames 1..4 of the turntable, each
    // the image `illum render --frames f..f+1` writes on this machine.
    let turntable = scene("turntable.toml");
    let opts = [
        "--mode", "global", "--width", "16", "--height", "16", "--spp", "8",
    ];
    let frames_dir = d.join("frames");
    let pattern = frames_dir.join("spin-###.exr");
    let submit = Command::new("bash")
        .arg(script("frames.sh"))
        .args([turntable.as_str(), "1..4", pattern.to_str().unwrap()])
        .args(opts)
        .env("SLURM_CONF", &conf)
        .env("ILLUM", env!("CARGO_BIN_EXE_illum"))
        .current_dir(d)
        .output()
        .unwrap();
    assert!(submit.status.success(), "frames.sh: {}", stderr(&submit));
    let array = String::from_utf8_lossy(&submit.stdout).trim().to_string();
    wait_until_done(&array, &conf, &|| logs_in(&frames_dir));
    let mut written: Vec<String> = std::fs::read_dir(&frames_dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".exr"))
        .collect();
    written.sort();
    assert_eq!(
        written,
        ["spin-001.exr", "spin-002.exr", "spin-003.exr"],
        "{}",
        logs_in(&frames_dir)
    );
    let alone = d.join("alone-#.exr");
    let mut args = vec!["render", &turntable, "--frames", "2..3", "-q", "-o"];
    args.push(alone.to_str().unwrap());
    args.extend(opts);
    let out = illum(&args, d);
    assert!(out.status.success(), "{}", stderr(&out));
    let (a, b) = (
        read_exr(d.join("alone-2.exr")).unwrap(),
        read_exr(frames_dir.join("spin-002.exr")).unwrap(),
    );
    assert_eq!(colour(&a), colour(&b), "frame 2 from the array and alone");
}
