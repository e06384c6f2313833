//! `illum render` and `illum` with no arguments: load, render with the chosen backends, write.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use illum::image::{
    CameraMatrices, ExrMetadata, ExrOptions, ExrPrecision, FileFormat, PngOptions, SppRange,
};
use illum::raster::{self, RasterOptions};
use illum::scene::{self, Scene};
use illum::trace::{self, TraceOptions};

use super::args::RenderArgs;
use super::choices::Mode;
use super::interrupt;
use super::output::{report, write};
use super::render_flags;
use super::scene_flags::SetFlags;
use super::values;

/// `illum` alone: the embedded default scene, with every renderer this machine has. Without
/// Vulkan the local image is skipped with a note; any other local failure is reported after the
/// global image is written, and the exit status is 1.
pub fn default_scene(set: &SetFlags, quiet: bool) -> anyhow::Result<ExitCode> {
    let scene = set.load(None, None)?;
    let outputs = default_outputs(Path::new("out"), &scene.name);
    let png = PngOptions::default();
    let exr = ExrOptions {
        // The scene's alpha and background, for compositing.
        alpha: true,
        metadata: metadata(&scene),
        ..ExrOptions::default()
    };
    let mut wrote = Vec::new();
    let mut local_failed = false;
    match render_local(
        &scene,
        &RasterOptions::default(),
        &outputs.local,
        &png,
        &exr,
    ) {
        Ok(files) => wrote.extend(files),
        Err(e) if super::vulkan_unavailable(&e) => eprintln!(
            "illum: local renderer unavailable, skipping it: {}",
            super::error_message(&e)
        ),
        Err(e) => {
            eprintln!("illum: error: {}", super::error_message(&e));
            local_failed = true;
        }
    }
    let opts = TraceOptions {
        progress: !quiet,
        ..TraceOptions::from_scene(&scene)
    };
    wrote.extend(render_global(
        &scene,
        opts,
        &outputs.global,
        &png,
        &exr,
        quiet,
    )?);
    report(&wrote, quiet);
    Ok(exit_status(local_failed))
}

fn exit_status(failed: bool) -> ExitCode {
    if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}

/// `illum render`. Every option is checked before anything renders; with `--mode both` a local
/// failure (no Vulkan, say) is reported, the global image is still written, and the exit
/// status is 1.
pub fn render(args: &RenderArgs, quiet: bool) -> anyhow::Result<ExitCode> {
    args.check_combinations()?;
    if let Some(manifest) = &args.manifest {
        return super::render_manifest::render_manifest(args, manifest, quiet);
    }
    if !args.more_scenes.is_empty() || args.frames.is_some() {
        return super::frames::render_batch(args, quiet);
    }
    let path = args
        .scene
        .as_deref()
        .expect("clap requires SCENE without --manifest");
    let scene = load(path, args)?;
    render_scene(&scene, args, args.output.as_deref(), &scene.name, quiet)
}

/// Loads `path` with the command line's `--set` overrides, size and render flags on top.
pub(super) fn load(path: &Path, args: &RenderArgs) -> anyhow::Result<Scene> {
    let scene = args.set.load(Some("render"), Some(path))?;
    apply_flags(scene, path, args)
}

/// A scene loaded from `path` (with the `--set`s) with the size and render flags on top.
pub(super) fn apply_flags(
    mut scene: Scene,
    path: &Path,
    args: &RenderArgs,
) -> anyhow::Result<Scene> {
    values::apply_size("render", &mut scene, args.width, args.height)?;
    render_flags::apply(&mut scene, &args.local, &args.path);
    // The loader validated everything; only the settings changed since.
    scene::validate_settings(&scene, path)?;
    Ok(scene)
}

/// Renders a loaded scene into `output` (or ./out/DEFAULT_NAME-local.png and the rest).
pub(super) fn render_scene(
    scene: &Scene,
    args: &RenderArgs,
    output: Option<&Path>,
    default_name: &str,
    quiet: bool,
) -> anyhow::Result<ExitCode> {
    let global = matches!(args.mode, Mode::Global | Mode::Both);
    let trace_options = render_flags::trace_options(scene, &args.path, &args.sampling, quiet);
    if args.samples.is_some() || args.tile.is_some() {
        return super::shard::render_shard(args, scene, trace_options, output, quiet);
    }
    values::check_budget("render", &trace_options)?;

    let outputs = match output {
        Some(file) => {
            FileFormat::from_path(file)?;
            explicit_outputs(file, args.mode)
        }
        None => default_outputs(Path::new("out"), default_name),
    };
    let display = args.display.transform();
    let png = PngOptions {
        bits: args.bits,
        exposure: display.exposure,
        tonemap: display.tonemap,
        encoding: display.encoding,
        ..PngOptions::default()
    };
    let exr = ExrOptions {
        precision: if args.half {
            ExrPrecision::F16
        } else {
            ExrPrecision::F32
        },
        // The scene's alpha and background, for compositing.
        alpha: true,
        metadata: metadata(scene),
    };

    let mut wrote = Vec::new();
    let mut local_failed = false;
    if matches!(args.mode, Mode::Local | Mode::Both) {
        let opts = args.local.raster_options(RasterOptions {
            aovs: args.aov,
            color_format: args.color_format,
            ..RasterOptions::default()
        });
        // The UNORM formats hold only [0, 1]: they imply clamping.
        let unorm = !args.color_format.is_hdr();
        let clamp = match (args.hdr, args.clamp || unorm) {
            (true, _) => Some(false),
            (_, true) => Some(true),
            _ => None,
        };
        let local: Vec<_> = outputs.local.iter().map(|p| (p.clone(), clamp)).collect();
        match render_local_with(scene, &opts, &local, &png, &exr) {
            Ok(files) => wrote.extend(files),
            Err(e) if global => {
                eprintln!(
                    "illum: error: {} (the global image is rendered all the same)",
                    super::error_message(&e)
                );
                local_failed = true;
            }
            Err(e) => return Err(e),
        }
    }
    if global {
        wrote.extend(render_global(
            scene,
            trace_options,
            &outputs.global,
            &png,
            &exr,
            quiet,
        )?);
    }
    report(&wrote, quiet);
    Ok(exit_status(local_failed))
}

struct Outputs {
    local: Vec<PathBuf>,
    global: Vec<PathBuf>,
}

fn default_outputs(dir: &Path, name: &str) -> Outputs {
    let file = |mode: &str, ext: &str| dir.join(format!("{name}-{mode}.{ext}"));
    Outputs {
        local: vec![file("local", "png"), file("local", "exr")],
        global: vec![file("global", "png"), file("global", "exr")],
    }
}

/// `-o FILE`: that file, or with `--mode both` FILE with `-local` / `-global` before the extension.
fn explicit_outputs(file: &Path, mode: Mode) -> Outputs {
    let suffixed = |suffix: &str| {
        let stem = file.file_stem().unwrap_or_default().to_string_lossy();
        let ext = file.extension().unwrap_or_default().to_string_lossy();
        file.with_file_name(format!("{stem}-{suffix}.{ext}"))
    };
    match mode {
        Mode::Local => Outputs {
            local: vec![file.to_path_buf()],
            global: vec![],
        },
        Mode::Global => Outputs {
            local: vec![],
            global: vec![file.to_path_buf()],
        },
        Mode::Both => Outputs {
            local: vec![suffixed("local")],
            global: vec![suffixed("global")],
        },
    }
}

/// Every file that rendering into `-o file` with `mode` writes.
pub(super) fn output_files(file: &Path, mode: Mode) -> Vec<PathBuf> {
    let outputs = explicit_outputs(file, mode);
    outputs.local.into_iter().chain(outputs.global).collect()
}

fn render_local(
    scene: &Scene,
    opts: &RasterOptions,
    files: &[PathBuf],
    png: &PngOptions,
    exr: &ExrOptions,
) -> anyhow::Result<Vec<PathBuf>> {
    let files: Vec<_> = files.iter().map(|p| (p.clone(), None)).collect();
    render_local_with(scene, opts, &files, png, exr)
}

/// Renders once per clamping mode the files need: clamped (per vertex, like OpenGL) for PNG
/// unless `--hdr`, unclamped for EXR unless `--clamp`.
fn render_local_with(
    scene: &Scene,
    opts: &RasterOptions,
    files: &[(PathBuf, Option<bool>)],
    png: &PngOptions,
    exr: &ExrOptions,
) -> anyhow::Result<Vec<PathBuf>> {
    let mut wrote = Vec::new();
    for clamp in [true, false] {
        let mine: Vec<&PathBuf> = files
            .iter()
            .filter(|(p, forced)| {
                forced.unwrap_or(FileFormat::from_path(p).ok() == Some(FileFormat::Png)) == clamp
            })
            .map(|(p, _)| p)
            .collect();
        if mine.is_empty() {
            continue;
        }
        let start = Instant::now();
        let rendered = raster::render(
            scene,
            &RasterOptions {
                clamp,
                ..opts.clone()
            },
        )
        .context("local renderer (Vulkan)")?
        .rendered;
        let seconds = start.elapsed().as_secs_f64();
        log::info!("local render took {seconds:.3} s");
        let mut exr = exr.clone();
        exr.metadata.renderer = Some("local".into());
        exr.metadata.render_seconds = Some(seconds);
        for path in mine {
            write(path, &rendered, png, &exr)?;
            wrote.push(path.clone());
        }
    }
    Ok(wrote)
}

fn render_global(
    scene: &Scene,
    mut opts: TraceOptions,
    files: &[PathBuf],
    png: &PngOptions,
    exr: &ExrOptions,
    quiet: bool,
) -> anyhow::Result<Vec<PathBuf>> {
    if files.is_empty() {
        return Ok(Vec::new());
    }
    // Layers only for an EXR: a PNG-only render keeps a third of the film.
    opts.layers = files
        .iter()
        .any(|p| FileFormat::from_path(p).ok() == Some(FileFormat::Exr));
    // The first Ctrl-C stops the render; it then writes what each pixel has.
    let listening = interrupt::listen();
    opts.cancel = Some(listening.flag());
    let out = trace::render(scene, &opts).context("global renderer (path tracer)")?;
    drop(listening);
    if out.stats.stop == trace::StopReason::Cancelled && out.stats.spp_max == 0 {
        // Nothing rendered yet: keep what the outputs held.
        interrupt::abort();
    }
    let s = &out.stats;
    if !quiet {
        eprintln!(
            "global: {} in {:.2} s, BVH {:.3} s, {:.2} Mrays/s, relative error {:.4}, \
             stopped: {}",
            s.spp_words(),
            s.time.as_secs_f64(),
            s.build_time.as_secs_f64(),
            s.rays_per_s / 1e6,
            s.rel_error,
            s.stop.words(opts.spp)
        );
        if s.dropped_samples > 0 {
            eprintln!("global: dropped {} non-finite samples", s.dropped_samples);
        }
        log::info!(
            "global: {}",
            if s.lanes {
                "eight paths at a time in SIMD lanes"
            } else {
                "one path at a time (the scene or the CPU rules out SIMD lanes)"
            }
        );
    }
    let mut exr = exr.clone();
    let m = &mut exr.metadata;
    m.renderer = Some("global".into());
    m.seed = Some(opts.seed);
    m.spp = Some(SppRange {
        min: s.spp_min,
        mean: s.spp_mean,
        max: s.spp_max,
    });
    m.render_seconds = Some(s.time.as_secs_f64());
    for path in files {
        write(path, &out.rendered, png, &exr)?;
    }
    Ok(files.to_vec())
}

/// What every EXR of this process says about itself: software, command line, date, the scene
/// and its camera (each renderer adds its own figures).
pub(super) fn metadata(scene: &Scene) -> ExrMetadata {
    let camera = &scene.camera;
    ExrMetadata {
        scene: Some(scene.name.clone()),
        camera: Some(CameraMatrices {
            view: camera.view(),
            projection: camera.projection(scene.settings.aspect()),
        }),
        ..ExrMetadata::for_this_process()
    }
}
