//! Sharded renders (`render --samples A..B`, `--tile I/N`) merged by `illum merge` equal the
//! one-machine render bit for bit (colour, alpha and every layer, and the header's scene, seed,
//! spp and camera), for 1, 2, 3 and 7 shards of both kinds, in any order; parts that do not
//! belong together or do not cover the render once are refused by name.

mod cli_support;

use std::path::{Path, PathBuf};

use cli_support::{illum, scene, stderr};
use illum::image::{read_exr, read_exr_matrices, read_exr_metadata};

/// 72 spp: passes 8, 16, 32, 64, 72 on one machine; nine packets of eight to share out.
const SPP: u32 = 72;

fn base_args(scene_file: &str) -> Vec<String> {
    [
        "render",
        scene_file,
        "--mode",
        "global",
        "--width",
        "20",
        "--height",
        "14",
        "--spp",
        &SPP.to_string(),
        "-q",
    ]
    .map(String::from)
    .to_vec()
}

fn run(args: &[String], dir: &Path) {
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    let out = illum(&a, dir);
    assert!(out.status.success(), "illum {a:?}: {}", stderr(&out));
}

fn one_machine(scene_file: &str, dir: &Path) -> PathBuf {
    let path = dir.join("one.exr");
    let mut args = base_args(scene_file);
    // One thread here, every core for the shards: the image depends on neither.
    args.extend(["--threads", "1", "-o"].map(String::from));
    args.push(path.to_string_lossy().into_owned());
    run(&args, dir);
    path
}

/// Renders the parts: sample ranges (`by_samples`) or row tiles, `n` of them.
fn shards(scene_file: &str, dir: &Path, n: u32, by_samples: bool) -> Vec<PathBuf> {
    (0..n)
        .map(|i| {
            let path = dir.join(format!("part-{n}-{by_samples}-{i}.exr"));
            let mut args = base_args(scene_file);
            if by_samples {
                // Multiples of 8: nine packets shared out as evenly as they go.
                let edge = |k: u32| (k * (SPP / 8) / n) * 8;
                args.extend(["--samples".into(), format!("{}..{}", edge(i), edge(i + 1))]);
            } else {
                args.extend(["--tile".into(), format!("{i}/{n}")]);
            }
            args.extend(["-o".into(), path.to_string_lossy().into_owned()]);
            run(&args, dir);
            path
        })
        .collect()
}

fn merge(parts: &[PathBuf], out: &Path, dir: &Path) -> std::process::Output {
    let mut args = vec!["merge".to_string()];
    args.extend(parts.iter().map(|p| p.to_string_lossy().into_owned()));
    args.extend(["-o".into(), out.to_string_lossy().into_owned()]);
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    illum(&a, dir)
}

fn assert_bit_identical(a: &Path, b: &Path) {
    let (x, y) = (read_exr(a).unwrap(), read_exr(b).unwrap());
    let bits = |v: &[f32]| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
    let colour = |r: &illum::image::Rendered| {
        bits(
            &r.color
                .pixels
                .iter()
                .flat_map(|p| p.to_array())
                .collect::<Vec<_>>(),
        )
    };
    assert_eq!(colour(&x), colour(&y), "colour of {}", b.display());
    let names =
        |r: &illum::image::Rendered| r.layers.iter().map(|l| l.name.clone()).collect::<Vec<_>>();
    assert_eq!(names(&x), names(&y));
    assert!(x.layers.len() >= 10, "every AOV layer: {:?}", names(&x));
    for (l, m) in x.layers.iter().zip(&y.layers) {
        assert_eq!(
            bits(&l.data),
            bits(&m.data),
            "layer {} of {}",
            l.name,
            b.display()
        );
    }
    let (ma, mb) = (read_exr_metadata(a).unwrap(), read_exr_metadata(b).unwrap());
    assert_eq!(
        (ma.scene, ma.seed, ma.spp, ma.renderer),
        (mb.scene, mb.seed, mb.spp, mb.renderer)
    );
    assert_eq!(read_exr_matrices(a).unwrap(), read_exr_matrices(b).unwrap());
}

fn merged_equals_one_machine(scene_name: &str) {
    let dir = tempfile::tempdir().unwrap();
    let file = scene(scene_name);
    let one = one_machine(&file, dir.path());
    for by_samples in [true, false] {
        for n in [1, 2, 3, 7] {
            let mut parts = shards(&file, dir.path(), n, by_samples);
            // In the order they might finish in: reversed and rotated.
            parts.reverse();
            parts.rotate_left(n as usize / 2);
            let out = dir.path().join(format!("merged-{n}-{by_samples}.exr"));
            let m = merge(&parts, &out, dir.path());
            assert!(m.status.success(), "{}", stderr(&m));
            assert_bit_identical(&one, &out);
        }
    }
}

/// The Cornell box lit by its area light: eight paths at a time in SIMD lanes where the CPU
/// has them.
#[test]
fn merged_shards_equal_the_one_machine_render_cbox() {
    merged_equals_one_machine("cbox-area.toml");
}

/// A spot light and specular materials: one path at a time.
#[test]
fn merged_shards_equal_the_one_machine_render_spotlight() {
    merged_equals_one_machine("spotlight.toml");
}

/// The same shards merged to PNG give the one-machine PNG byte for byte.
#[test]
fn merged_png_equals_the_one_machine_png() {
    let dir = tempfile::tempdir().unwrap();
    let file = scene("cbox-area.toml");
    let mut args = base_args(&file);
    args.extend(["-o".into(), "one.png".into()]);
    run(&args, dir.path());
    let parts = shards(&file, dir.path(), 2, true);
    let m = merge(&parts, &dir.path().join("m.png"), dir.path());
    assert!(m.status.success(), "{}", stderr(&m));
    let read = |n: &str| std::fs::read(dir.path().join(n)).unwrap();
    assert_eq!(read("one.png"), read("m.png"));
}

fn refused(parts: &[PathBuf], dir: &Path, want: &str) {
    let out = dir.join("refused.exr");
    let m = merge(parts, &out, dir);
    assert_eq!(m.status.code(), Some(1), "{}", stderr(&m));
    assert!(
        stderr(&m).contains(want),
        "want {want:?} in: {}",
        stderr(&m)
    );
    assert!(!out.exists(), "no output when refused");
}

#[test]
fn parts_that_do_not_belong_together_are_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let file = scene("cbox-area.toml");
    let part = |name: &str, extra: &[&str]| {
        let path = d.join(name);
        let mut args = base_args(&file);
        args.extend(extra.iter().map(|s| s.to_string()));
        args.extend(["-o".into(), path.to_string_lossy().into_owned()]);
        run(&args, d);
        path
    };
    let a = part("a.exr", &["--samples", "0..32"]);
    let b = part("b.exr", &["--samples", "32..72"]);
    let seed3 = part("seed3.exr", &["--samples", "32..72", "--seed", "3"]);
    refused(
        &[a.clone(), seed3],
        d,
        "part seed3.exr has seed 3, a.exr seed",
    );
    let deep = part("deep.exr", &["--samples", "32..72", "--max-depth", "2"]);
    refused(
        &[a.clone(), deep],
        d,
        "part deep.exr has settings max_depth 2",
    );
    let mut other = base_args(&scene("spotlight.toml"));
    other.extend(["--samples", "32..72", "-o", "other.exr"].map(String::from));
    run(&other, d);
    refused(
        &[a.clone(), d.join("other.exr")],
        d,
        "part other.exr has scene",
    );
    let mut wide = base_args(&file);
    wide[5] = "22".into();
    wide.extend(["--samples", "32..72", "-o", "wide.exr"].map(String::from));
    run(&wide, d);
    refused(
        &[a.clone(), d.join("wide.exr")],
        d,
        "part wide.exr has size 22x14, a.exr size 20x14",
    );
    let over = part("over.exr", &["--samples", "24..72"]);
    refused(
        &[a.clone(), over],
        d,
        "parts a.exr and over.exr overlap at samples 24..32",
    );
    refused(std::slice::from_ref(&b), d, "samples 0..32 are in no part");
    refused(std::slice::from_ref(&a), d, "samples 32..72 are in no part");
    let t0 = part("t0.exr", &["--tile", "0/3"]);
    let t2 = part("t2.exr", &["--tile", "2/3"]);
    refused(&[t0.clone(), t2], d, "no part holds tile 1/3");
    refused(&[t0, a.clone()], d, "tile count");
    std::fs::write(
        d.join("plain.exr"),
        std::fs::read(one_machine(&file, d)).unwrap(),
    )
    .unwrap();
    refused(
        &[d.join("plain.exr")],
        d,
        "plain.exr: not a partial render of illum",
    );
    // And the merge of the two good parts works.
    let m = merge(&[b, a], &d.join("ok.exr"), d);
    assert!(m.status.success(), "{}", stderr(&m));
}

/// Shard options that cannot merge exactly are usage errors (exit 2) naming the flag.
#[test]
fn shard_options_that_cannot_merge_exactly_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let file = scene("cbox-area.toml");
    for (extra, want) in [
        (vec!["--samples", "0..40", "--time", "1s"], "--time"),
        (
            vec!["--samples", "0..40", "--target-error", "0.1"],
            "--target-error",
        ),
        (
            vec!["--samples", "0..40", "--adaptive", "0.1"],
            "--adaptive",
        ),
        (vec!["--tile", "0/2", "--distribute"], "--distribute"),
        (vec!["--samples", "4..40"], "multiples of 8"),
        (vec!["--samples", "0..80"], "goes past the 72 samples"),
        (vec!["--samples", "8..8"], "empty"),
        (vec!["--tile", "2/2"], "below the count"),
        (
            vec!["--tile", "0/15"],
            "more tiles than the image's 14 rows",
        ),
    ] {
        let mut args = base_args(&file);
        args.extend(extra.iter().map(|s| s.to_string()));
        args.extend(["-o", "x.exr"].map(String::from));
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = illum(&a, dir.path());
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(want), "{extra:?}: {}", stderr(&out));
        assert!(!dir.path().join("x.exr").exists());
    }
}
