//! `illum check --manifest SUITE.toml --shard I/N`: shards 0/2 and 1/2 of a suite together run
//! every test exactly once, each shard's exit status is the worst of its tests, and a test that
//! cannot run is reported while the others still run.

mod cli_support;

use std::collections::BTreeSet;
use std::path::Path;

use cli_support::{illum, scene, stderr, stdout};

/// Five path-traced tests of one scene at five seeds (exact: RMSE 0 against the blessed EXR).
fn write_suite(dir: &Path) -> String {
    let scene = scene("default.toml");
    let text: String = (0..5)
        .map(|i| {
            format!(
                "[[test]]\nscene = {scene:?}\nreference = \"ref-{i}.exr\"\nmode = \"global\"\n\
                 metric = \"rmse\"\nthreshold = 0.0\nwidth = 12\nheight = 12\nspp = 8\nseed = {i}\n\n"
            )
        })
        .collect();
    let path = dir.join("suite.toml");
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

/// Runs one shard; its exit code and the indices of the tests it reported.
fn shard(suite: &str, shard: &str, dir: &Path) -> (Option<i32>, BTreeSet<usize>) {
    let out = illum(&["check", "--manifest", suite, "--shard", shard], dir);
    let ran = stdout(&out)
        .lines()
        .chain(stderr(&out).lines())
        .filter_map(|l| {
            let rest = l
                .strip_prefix("test ")
                .or_else(|| l.split_once(": test ").map(|(_, r)| r))?;
            rest.split(' ').next()?.parse().ok()
        })
        .collect();
    (out.status.code(), ran)
}

#[test]
fn two_shards_cover_the_suite_once_with_the_worst_status() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let suite = write_suite(d);
    let bless = illum(&["check", "--manifest", &suite, "--update", "-q"], d);
    assert!(bless.status.success(), "{}", stderr(&bless));
    let (code0, ran0) = shard(&suite, "0/2", d);
    let (code1, ran1) = shard(&suite, "1/2", d);
    assert_eq!((code0, code1), (Some(0), Some(0)));
    assert_eq!(ran0, BTreeSet::from([0, 2, 4]));
    assert_eq!(ran1, BTreeSet::from([1, 3]));

    // With -o, each test's pictures go into a folder of its name, so none overwrites another's.
    let out = illum(&["check", "--manifest", &suite, "-o", "pics", "-q"], d);
    assert!(out.status.success(), "{}", stderr(&out));
    for i in 0..5 {
        let actual = d.join(format!("pics/ref-{i}/ref-{i}-actual.png"));
        assert!(actual.is_file(), "{} is missing", actual.display());
    }

    // Test 1 now holds another seed's image: shard 1/2 fails, 0/2 still passes.
    std::fs::copy(d.join("ref-3.exr"), d.join("ref-1.exr")).unwrap();
    assert_eq!(shard(&suite, "1/2", d), (Some(1), BTreeSet::from([1, 3])));
    assert_eq!(shard(&suite, "0/2", d).0, Some(0));

    // A missing reference is an error for that test; the shard's other tests still run.
    std::fs::remove_file(d.join("ref-0.exr")).unwrap();
    assert_eq!(
        shard(&suite, "0/2", d),
        (Some(1), BTreeSet::from([0, 2, 4]))
    );
}

#[test]
fn suite_options_are_checked_by_clap() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let suite = write_suite(d);
    for args in [
        vec!["check", "--shard", "0/2"],
        vec!["check", "--manifest", &suite, "--mode", "global"],
        vec!["check", "--manifest", &suite, "--shard", "2/2"],
        vec!["check", "--manifest", &suite, scene("default.toml").leak()],
    ] {
        let out = illum(&args, d);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
    }
    let bad = d.join("bad.toml");
    std::fs::write(
        &bad,
        "[[test]]\nscene = \"a.toml\"\nreference = \"a.png\"\nmetric = \"psnr\"\n",
    )
    .unwrap();
    let out = illum(&["check", "--manifest", bad.to_str().unwrap()], d);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("bad.toml: `test[0].metric`"),
        "{}",
        stderr(&out)
    );
}
