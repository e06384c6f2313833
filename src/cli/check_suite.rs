//! `illum check --manifest SUITE.toml [--shard I/N]`: the tests of a suite, or of one shard of
//! it (test `i` runs in shard `i mod N`), one after another. A test that cannot run (a missing
//! reference, no Vulkan) is reported and the others still run; the exit status is the worst of
//! them: 0 all passed, 1 a mismatch or an error, 2 bad usage in a test (its `spp = 0` with no
//! time budget, say).

use std::path::Path;
use std::process::ExitCode;

use illum::check::manifest::{self, TestCase};

use super::check::{CheckArgs, run_test};

pub fn check_suite(args: &CheckArgs, path: &Path, quiet: bool) -> anyhow::Result<ExitCode> {
    let suite = manifest::load_manifest(path)?;
    let (index, count) = args.shard.unwrap_or((0, 1));
    let mut worst = 0u8;
    let mut ran = 0usize;
    for (i, test) in suite.shard(index, count) {
        ran += 1;
        let labelled = TestCase {
            name: format!("test {i} ({})", test.name),
            ..test.clone()
        };
        // With -o DIR each test's pictures go into DIR/NAME/ (names are unique in a suite).
        let output = args.output.as_ref().map(|d| d.join(test.folder()));
        let code = match run_test(&labelled, args, output.as_deref(), quiet) {
            Ok(code) if code == ExitCode::SUCCESS => 0,
            Ok(code) if code == ExitCode::from(2) => 2,
            Ok(_) => 1,
            Err(e) => {
                eprintln!(
                    "illum: error: {}: {}",
                    labelled.name,
                    super::error_message(&e)
                );
                if e.downcast_ref::<clap::Error>().is_some() {
                    2
                } else {
                    1
                }
            }
        };
        worst = worst.max(code);
    }
    if !quiet {
        println!(
            "shard {index}/{count} of {}: {ran} of {} tests, {}",
            path.display(),
            suite.tests.len(),
            if worst == 0 {
                "all passed"
            } else {
                "not all passed"
            }
        );
    }
    Ok(ExitCode::from(worst))
}
