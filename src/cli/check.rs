//! `illum check SCENE --reference REF`: render, compare, exit non-zero on failure.
//!
//! Exit codes: 0 the render matches (or the reference was blessed with `--update`); 1 it does
//! not match, or the check could not run (missing reference, unreadable file, no renderer: the
//! message says which, also for a reference of another size than the render, refused before
//! rendering); 2 bad usage (clap's own code, also for `--statistical` without
//! `--mode global` and `--spp 0` with no time budget or target error).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::{Args, ValueEnum};
use illum::check::manifest::TestCase;
use illum::check::{self, CheckError, Mode};
use illum::raster::RasterOptions;
use illum::scene;
use illum::testing::{Artifacts, Check, CheckOptions, Metric, StatisticalOptions};

use super::render_flags::{self, LocalFlags, PathFlags, SamplingFlags};
use super::scene_flags::SetFlags;
use super::values;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CheckMode {
    /// OpenGL's fixed-function lighting on Vulkan.
    Local,
    /// The path tracer.
    Global,
}

#[derive(Debug, Args)]
#[command(after_help = "\
The image size is the reference's unless --width/--height are given; a size
that differs from the reference's is refused before rendering (exit 1, naming
both). Always writes NAME-actual.png and NAME-difference.png (NAME: the
reference's file stem) into -o DIR, or beside the reference. Exit status:
0 match (or blessed), 1 mismatch or error, 2 bad usage.

Examples:
  illum check scenes/spotlight.toml \\
      --reference tests/data/references/spotlight-local.png -o out
  illum check scenes/cbox-area.toml --mode global --statistical --spp 64 \\
      --reference tests/data/references/cbox-area-global.exr -o out
  # bless the current render as the reference
  illum check scenes/spotlight.toml --reference ref.png --update")]
pub struct CheckArgs {
    /// Scene file: .toml, .obj, .gltf or .glb (or a whole suite: --manifest).
    #[arg(required_unless_present = "manifest")]
    pub scene: Option<PathBuf>,
    #[command(flatten)]
    pub set: SetFlags,
    /// Reference image: .png or .exr (statistical: an EXR with variance and samples layers).
    #[arg(long, required_unless_present = "manifest")]
    pub reference: Option<PathBuf>,
    /// Which renderer's image is checked. One image meets one reference, so there is no
    /// `both` here (`illum render`'s default) and the default is the local renderer's.
    #[arg(long, value_enum, default_value_t = CheckMode::Local)]
    pub mode: CheckMode,
    /// Metric of the deterministic check.
    #[arg(
        long,
        default_value = "flip-mean",
        value_parser = PossibleValuesParser::new(["flip-mean", "flip-p99", "rmse", "relmse"])
            .try_map(|s| s.parse::<Metric>())
    )]
    pub metric: Metric,
    /// Pass when the metric is at most this (a finite number of at least 0).
    #[arg(
        long,
        default_value_t = 0.01,
        allow_negative_numbers = true,
        value_parser = values::non_negative_f64
    )]
    pub threshold: f64,
    /// Statistical test (per-pixel Welch t-test, Šidák-corrected, ≥ 99.75 % of pixels accept)
    /// against a mean + variance EXR; needs `--mode global`.
    #[arg(long)]
    pub statistical: bool,
    /// Bless: write the render as the new reference (then compare with it).
    #[arg(long)]
    pub update: bool,
    /// Where the -actual and -difference pictures go (default: beside the reference).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Image width (default: the reference's; alone, the height keeps the scene's aspect ratio).
    #[arg(long, value_parser = values::image_side())]
    pub width: Option<u32>,
    /// Image height (default: the reference's; alone, the width keeps the scene's aspect ratio).
    #[arg(long, value_parser = values::image_side())]
    pub height: Option<u32>,
    #[command(flatten)]
    pub local: LocalFlags,
    #[command(flatten)]
    pub path: PathFlags,
    #[command(flatten)]
    pub sampling: SamplingFlags,
    /// A suite of image tests instead of SCENE and --reference: `[[test]]` tables of scene,
    /// reference, mode, metric, threshold, statistical, width, height, spp, seed.
    #[arg(
        long,
        conflicts_with_all = [
            "scene", "reference", "mode", "metric", "threshold", "statistical", "width",
            "height", "spp", "seed",
        ],
        help_heading = "Suites"
    )]
    pub manifest: Option<PathBuf>,
    /// Run only the suite's tests whose index i (0-based, in file order) has i mod N = I; the
    /// exit status is the worst of them.
    #[arg(long, value_name = "I/N", value_parser = values::tile, requires = "manifest", help_heading = "Suites")]
    pub shard: Option<(u32, u32)>,
}

pub fn check(args: &CheckArgs, quiet: bool) -> anyhow::Result<ExitCode> {
    if let Some(manifest) = &args.manifest {
        return super::check_suite::check_suite(args, manifest, quiet);
    }
    if args.statistical && args.mode != CheckMode::Global {
        return Err(values::usage_error(
            Some("check"),
            clap::error::ErrorKind::ArgumentConflict,
            "--statistical needs --mode global (path-traced output)",
        )
        .into());
    }
    let test = TestCase {
        name: String::new(),
        scene: args
            .scene
            .clone()
            .expect("clap requires SCENE without --manifest"),
        reference: args.reference.clone().expect("clap requires --reference"),
        mode: match args.mode {
            CheckMode::Local => Mode::Local,
            CheckMode::Global => Mode::Global,
        },
        metric: args.metric,
        threshold: args.threshold,
        statistical: args.statistical,
        width: args.width,
        height: args.height,
        // --spp and --seed reach the render through the shared flags; only a suite's tests
        // carry their own.
        spp: None,
        seed: None,
    };
    run_test(&test, args, args.output.as_deref(), quiet)
}

/// Renders and compares one test, writing its pictures into `output` (or beside the reference);
/// `args` gives what applies to every test of a suite (`--update`, `--set` and the render
/// flags; a test's own size, spp and seed win). A test with a name (of a suite) prints it with
/// its outcome.
pub(super) fn run_test(
    t: &TestCase,
    args: &CheckArgs,
    output: Option<&Path>,
    quiet: bool,
) -> anyhow::Result<ExitCode> {
    let mut scene = args.set.load(Some("check"), Some(&t.scene))?;
    if t.width.is_none() && t.height.is_none() {
        // The reference's size, so that a check of a scene at its own size needs no flags.
        if let Some((w, h)) = check::reference_size(&t.reference)? {
            (scene.settings.width, scene.settings.height) = (w, h);
        }
    }
    values::apply_size("check", &mut scene, t.width, t.height)?;
    render_flags::apply(&mut scene, &args.local, &args.path);
    if let Some(seed) = t.seed {
        scene.settings.seed = seed;
    }
    // The loader validated everything; only the settings changed since.
    scene::validate_settings(&scene, &t.scene)?;
    let update = args.update || illum::testing::update_requested();
    let test = if t.statistical {
        Check::Statistical(StatisticalOptions {
            output_dir: output.map(Path::to_path_buf),
            update,
            artifacts: Artifacts::Always,
            ..StatisticalOptions::default()
        })
    } else {
        Check::Metric(CheckOptions {
            output_dir: output.map(Path::to_path_buf),
            update,
            artifacts: Artifacts::Always,
            ..CheckOptions::new(t.metric, t.threshold)
        })
    };
    // A PNG reference holds what OpenGL shows (clamped); an EXR keeps HDR values.
    let png_reference = t
        .reference
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    let raster_options = args.local.raster_options(RasterOptions {
        clamp: png_reference,
        ..RasterOptions::default()
    });
    let mut trace_options = render_flags::trace_options(&scene, &args.path, &args.sampling, quiet);
    if let Some(spp) = t.spp {
        trace_options.spp = spp;
    }
    if t.mode == Mode::Global {
        values::check_budget("check", &trace_options)?;
    }
    let outcome = match check::check_scene(
        &scene,
        t.mode,
        &t.reference,
        &test,
        &raster_options,
        &trace_options,
    ) {
        Ok(outcome) => outcome,
        Err(CheckError::StatisticalNeedsGlobal) => {
            eprintln!("illum: error: {}", CheckError::StatisticalNeedsGlobal);
            return Ok(ExitCode::from(2));
        }
        Err(e) => return Err(e.into()),
    };
    if !quiet || !outcome.passed() {
        if t.name.is_empty() {
            println!("{outcome}");
        } else {
            println!("{}: {outcome}", t.name);
        }
    }
    Ok(if outcome.passed() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
