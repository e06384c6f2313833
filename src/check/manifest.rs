//! A suite of image tests in one TOML file, for `illum check --manifest SUITE.toml`: one
//! `[[test]]` table per test with the scene, the reference and the options `illum check` takes
//! for one test (`docs/distributed.md`, "Test suites"). Paths are relative to the manifest's
//! folder. [`Manifest::shard`] picks the tests of one CI job: index `i` (0-based, in file order)
//! goes to shard `i mod N`, so the shards of a suite cover every test exactly once and stay
//! balanced as tests are added anywhere.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::Mode;
pub use crate::manifest::ManifestError;
use crate::manifest::{self as shared, invalid};
use crate::testing::Metric;

/// One test of a suite, with every default filled in.
#[derive(Debug, Clone, PartialEq)]
pub struct TestCase {
    /// `name`, or the reference's file stem.
    pub name: String,
    pub scene: PathBuf,
    pub reference: PathBuf,
    pub mode: Mode,
    pub metric: Metric,
    pub threshold: f64,
    pub statistical: bool,
    pub width: Option<u32>,
    pub height: Option<u32>,
    pub spp: Option<u32>,
    pub seed: Option<u64>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Manifest {
    pub tests: Vec<TestCase>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TestSpec {
    name: Option<String>,
    scene: PathBuf,
    reference: PathBuf,
    mode: Option<String>,
    metric: Option<String>,
    threshold: Option<f64>,
    statistical: Option<bool>,
    width: Option<u32>,
    height: Option<u32>,
    spp: Option<u32>,
    seed: Option<u64>,
}

impl Manifest {
    /// The tests of shard `index` of `count` (`illum check --shard I/N`), with their indices
    /// in the suite.
    pub fn shard(&self, index: u32, count: u32) -> impl Iterator<Item = (usize, &TestCase)> {
        shared::shard(&self.tests, index, count)
    }
}

/// Reads and checks the suite at `path`.
pub fn load_manifest(path: &Path) -> Result<Manifest, ManifestError> {
    let specs = shared::read_tables(path, "test")?;
    manifest_from(specs, path)
}

/// Parses suite text; `path` names it in errors and its folder anchors relative paths.
pub fn parse_manifest(text: &str, path: &Path) -> Result<Manifest, ManifestError> {
    let specs = shared::parse_tables(text, path, "test")?;
    manifest_from(specs, path)
}

fn manifest_from(specs: Vec<TestSpec>, path: &Path) -> Result<Manifest, ManifestError> {
    let dir = shared::folder(path);
    let tests: Vec<TestCase> = specs
        .into_iter()
        .enumerate()
        .map(|(i, spec)| test_case(spec, i, dir, path))
        .collect::<Result<_, _>>()?;
    // Each test's pictures go into a folder of its own name under `-o`: two tests of one name
    // would overwrite each other's.
    for (i, t) in tests.iter().enumerate() {
        if let Some(j) = tests[..i].iter().position(|u| u.folder() == t.folder()) {
            return Err(invalid(
                path,
                format!("test[{i}].name"),
                format!(
                    "`{}` is test[{j}]'s name too (a test's name defaults to its reference's \
                     file stem, and names its folder of pictures): give one a `name`",
                    t.name
                ),
            ));
        }
    }
    Ok(Manifest { tests })
}

impl TestCase {
    /// The folder of this test's pictures under `check -o DIR`: its name, with anything but
    /// letters, digits, `.`, `-` and `_` replaced by `_`.
    pub fn folder(&self) -> String {
        self.name
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_') {
                    c
                } else {
                    '_'
                }
            })
            .collect()
    }
}

fn test_case(spec: TestSpec, i: usize, dir: &Path, path: &Path) -> Result<TestCase, ManifestError> {
    let field = |key: &str| format!("test[{i}].{key}");
    let mode = match spec.mode.as_deref() {
        None | Some("local") => Mode::Local,
        Some("global") => Mode::Global,
        Some(other) => {
            return Err(invalid(
                path,
                field("mode"),
                format!("`{other}` is not local or global"),
            ));
        }
    };
    let metric = match &spec.metric {
        None => Metric::FlipMean,
        Some(m) => m
            .parse()
            .map_err(|e: String| invalid(path, field("metric"), e))?,
    };
    let threshold = spec.threshold.unwrap_or(0.01);
    if !(threshold.is_finite() && threshold >= 0.0) {
        return Err(invalid(
            path,
            field("threshold"),
            format!("{threshold} must be a finite number of at least 0"),
        ));
    }
    let statistical = spec.statistical.unwrap_or(false);
    if statistical && mode != Mode::Global {
        return Err(invalid(
            path,
            field("statistical"),
            "the statistical test needs path-traced output: mode = \"global\"",
        ));
    }
    shared::check_sides(path, &format!("test[{i}]"), spec.width, spec.height)?;
    let name = spec.name.unwrap_or_else(|| {
        spec.reference
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    });
    Ok(TestCase {
        name,
        scene: dir.join(spec.scene),
        reference: dir.join(spec.reference),
        mode,
        metric,
        threshold,
        statistical,
        width: spec.width,
        height: spec.height,
        spp: spec.spp,
        seed: spec.seed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_tests_of_one_name_are_refused_by_field() {
        let text = "[[test]]\nscene = \"a.toml\"\nreference = \"r/x.png\"\n\n\
                    [[test]]\nscene = \"b.toml\"\nreference = \"s/x.png\"\n";
        let e = parse_manifest(text, Path::new("suite.toml")).unwrap_err();
        let ManifestError::Invalid { field, message, .. } = e else {
            panic!("{e}");
        };
        assert_eq!(field, "test[1].name");
        assert!(message.contains("test[0]"), "{message}");
        let named = text.replacen("scene = \"b.toml\"", "name = \"y\"\nscene = \"b.toml\"", 1);
        let m = parse_manifest(&named, Path::new("suite.toml")).unwrap();
        assert_eq!(m.tests[1].folder(), "y");
    }

    fn suite(n: usize) -> Manifest {
        let text: String = (0..n)
            .map(|i| format!("[[test]]\nscene = \"s{i}.toml\"\nreference = \"r{i}.png\"\n"))
            .collect();
        parse_manifest(&text, Path::new("suites/m.toml")).unwrap()
    }

    #[test]
    fn a_shard_holds_every_nth_test() {
        let m = suite(5);
        let names: Vec<&str> = m.shard(1, 2).map(|(_, t)| t.name.as_str()).collect();
        assert_eq!(names, ["r1", "r3"]);
    }

    #[test]
    fn defaults_are_illum_checks_and_paths_are_relative_to_the_manifest() {
        let t = &suite(1).tests[0];
        assert_eq!(t.scene, Path::new("suites/s0.toml"));
        assert_eq!(t.reference, Path::new("suites/r0.png"));
        assert_eq!(
            (t.mode, t.metric, t.threshold),
            (Mode::Local, Metric::FlipMean, 0.01)
        );
        assert!(!t.statistical);
    }

    #[test]
    fn bad_tests_are_refused_by_field() {
        let base = "[[test]]\nscene = \"a.toml\"\nreference = \"a.png\"\n";
        for (extra, field) in [
            ("mode = \"both\"", "`test[1].mode`"),
            ("metric = \"psnr\"", "`test[1].metric`"),
            ("threshold = -1.0", "`test[1].threshold`"),
            ("statistical = true", "`test[1].statistical`"),
            ("width = 0", "`test[1].width`"),
            ("colour = 1", "colour"),
        ] {
            let text = format!("{base}{base}{extra}\n");
            let err = parse_manifest(&text, Path::new("m.toml"))
                .unwrap_err()
                .to_string();
            assert!(
                err.starts_with("m.toml") && err.contains(field),
                "{extra}: {err}"
            );
        }
        let err = parse_manifest("", Path::new("m.toml"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("empty"), "{err}");
    }
}
