//! `illum render --manifest JOBS.toml [--shard I/N]`: each job writes what `illum render` with
//! the same options writes, bit for bit; paths are relative to the manifest's folder; the
//! shards 0/2 and 1/2 together render every job once; and bad jobs are refused by field
//! before anything renders.

mod cli_support;

use std::path::Path;

use cli_support::{illum, stderr};
use illum::image::read_exr;

const SCENE: &str = r#"
[camera]
eye = [0.0, 1.0, 5.0]
target = [0.0, 0.0, 0.0]
fovy = 40.0

[[light]]
position = [-3.0, 4.0, 5.0, 1.0]

[[object]]
mesh = { kind = "sphere", stacks = 8, slices = 12 }
material = "brass"

[[object]]
mesh = { kind = "plane", size = 6.0 }
translate = [0.0, -1.0, 0.0]

[render]
width = 12
height = 8
spp = 8
max_depth = 2

[animation]
frame_count = 4
orbit = { degrees_per_frame = 30.0 }
"#;

/// Three jobs in `d/jobs/`: a still with a seed, a still with an override and size, two frames.
const JOBS: &str = r#"
[[job]]
scene = "ball.toml"
output = "out/{scene}-seed3.exr"
mode = "global"
seed = 3

[[job]]
scene = "ball.toml"
output = "out/wide.exr"
mode = "global"
width = 16
spp = 16
set = ["camera.fovy=30"]

[[job]]
scene = "ball.toml"
output = "out/frame-##.exr"
mode = "global"
frames = "1..3"
"#;

fn bits(path: &Path) -> Vec<u32> {
    read_exr(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .color
        .pixels
        .iter()
        .flat_map(|p| p.to_array())
        .map(f32::to_bits)
        .collect()
}

fn setup(jobs: &str) -> (tempfile::TempDir, String) {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("jobs");
    std::fs::create_dir(&sub).unwrap();
    std::fs::write(sub.join("ball.toml"), SCENE).unwrap();
    let manifest = sub.join("jobs.toml");
    std::fs::write(&manifest, jobs).unwrap();
    (dir, manifest.to_string_lossy().into_owned())
}

fn run_ok(args: &[&str], dir: &Path) {
    let out = illum(args, dir);
    assert!(out.status.success(), "illum {args:?}: {}", stderr(&out));
}

#[test]
fn each_job_is_its_render_and_two_shards_render_every_job_once() {
    let (dir, manifest) = setup(JOBS);
    let d = dir.path();
    let out = d.join("jobs/out");
    run_ok(
        &["render", "--manifest", &manifest, "--shard", "1/2", "-q"],
        d,
    );
    let listing = |dir: &Path| {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    };
    assert_eq!(listing(&out), ["wide.exr"], "shard 1/2 renders job 1 alone");
    run_ok(
        &["render", "--manifest", &manifest, "--shard", "0/2", "-q"],
        d,
    );
    assert_eq!(
        listing(&out),
        ["ball-seed3.exr", "frame-01.exr", "frame-02.exr", "wide.exr"]
    );

    let scene = d.join("jobs/ball.toml");
    let scene = scene.to_str().unwrap();
    // `name` as -o; the file it names (frame 2 for a pattern).
    let alone = |extra: &[&str], name: &str| {
        let mut args = vec!["render", scene, "--mode", "global", "-q", "-o", name];
        args.extend(extra);
        run_ok(&args, d);
        bits(&d.join(name.replace('#', "2")))
    };
    assert_eq!(
        bits(&out.join("ball-seed3.exr")),
        alone(&["--seed", "3"], "a.exr")
    );
    assert_eq!(
        bits(&out.join("wide.exr")),
        alone(
            &["--width", "16", "--spp", "16", "--set", "camera.fovy=30"],
            "b.exr"
        )
    );
    alone(&["--frames", "2..3"], "c-#.exr");
    assert_eq!(bits(&out.join("frame-02.exr")), bits(&d.join("c-2.exr")));
    assert_ne!(bits(&out.join("frame-01.exr")), bits(&d.join("c-2.exr")));
}

/// Each bad job is refused with the manifest and the field named, exit 1, and nothing is
/// written: the good job before it does not render either.
#[test]
fn bad_jobs_are_refused_by_field_before_anything_renders() {
    let good = "[[job]]
scene = \"ball.toml\"
output = \"good.exr\"
mode = \"global\"
";
    for (bad, field) in [
        (
            "scene = \"missing.toml\"\noutput = \"x.exr\"",
            "`job[1].scene`",
        ),
        (
            "scene = \"ball.toml\"\noutput = \"good.exr\"",
            "`job[1].output`",
        ),
        (
            "scene = \"ball.toml\"\noutput = \"x.jpg\"",
            "`job[1].output`",
        ),
        (
            "scene = \"ball.toml\"\noutput = \"x.exr\"\nframes = \"0..2\"",
            "`job[1].output`",
        ),
        (
            "scene = \"ball.toml\"\noutput = \"f-#.exr\"\nframes = \"2..9\"",
            "`job[1].frames`",
        ),
        (
            "scene = \"ball.toml\"\noutput = \"f-#.exr\"\nframes = \"2\"",
            "`job[1].frames`",
        ),
        (
            "scene = \"ball.toml\"\noutput = \"x.exr\"\nmode = \"fast\"",
            "`job[1].mode`",
        ),
        (
            "scene = \"ball.toml\"\noutput = \"x.exr\"\nwidth = 0",
            "`job[1].width`",
        ),
        (
            "scene = \"ball.toml\"\noutput = \"x.exr\"\nset = [\"camera.fovy\"]",
            "`job[1].set[0]`",
        ),
        (
            "scene = \"ball.toml\"\noutput = \"x.exr\"\nset = [\"camera.fov=3\"]",
            "`job[1].set`",
        ),
        (
            "scene = \"ball.toml\"\noutput = \"x.exr\"\ncolour = 1",
            "`job[1]`",
        ),
        ("scene = \"ball.toml\"", "`job[1]`"),
    ] {
        let (dir, manifest) = setup(&format!("{good}\n[[job]]\n{bad}\n"));
        let out = illum(&["render", "--manifest", &manifest, "-q"], dir.path());
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{bad}: {err}");
        assert!(
            err.contains("jobs.toml: ") && err.contains(field),
            "{bad}: wants {field}: {err}"
        );
        assert!(
            !dir.path().join("jobs/good.exr").exists(),
            "{bad}: job 0 rendered"
        );
    }
}

/// Two jobs of one pattern collide unless `{scene}` or disjoint frames tell them apart.
#[test]
fn two_jobs_of_one_output_are_refused_unless_their_frames_are_disjoint() {
    let job = |frames: &str| {
        format!(
            "[[job]]\nscene = \"ball.toml\"\noutput = \"f-#.exr\"\nmode = \"global\"\n\
             frames = \"{frames}\"\n"
        )
    };
    let (dir, manifest) = setup(&format!("{}{}", job("0..2"), job("1..3")));
    let out = illum(
        &["render", "--manifest", &manifest, "--shard", "0/2", "-q"],
        dir.path(),
    );
    assert!(stderr(&out).contains("`job[1].output`"), "{}", stderr(&out));
    let (dir, manifest) = setup(&format!("{}{}", job("0..2"), job("2..3")));
    run_ok(&["render", "--manifest", &manifest, "-q"], dir.path());
    for f in 0..3 {
        assert!(
            dir.path().join(format!("jobs/f-{f}.exr")).exists(),
            "frame {f}"
        );
    }
    // Flags a job sets itself are refused beside --manifest (exit 2, usage).
    let out = illum(
        &["render", "--manifest", &manifest, "--spp", "4"],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
}
