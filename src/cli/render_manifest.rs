//! `illum render --manifest JOBS.toml [--shard I/N]`: a list of renders, one `[[job]]` table
//! each (a scene, its output pattern, optional frames, mode, size, spp, seed and `--set`
//! overrides), with paths relative to the manifest's folder. Each job renders exactly as
//! `illum render SCENE -o OUTPUT ...` with those options; `--shard I/N` renders the jobs whose
//! index `i` has `i mod N = I`, as `illum check --manifest --shard` does (the parsing and the
//! shards are `illum::manifest`'s). Every job of the run is loaded and checked, and no two may
//! write one file, before the first renders; errors name the manifest and the field
//! (`job[3].scene`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::ValueEnum;
use illum::image::FileFormat;
use illum::manifest::{self, ManifestError, invalid};
use illum::scene::{self, SceneError, SceneOverride};
use serde::Deserialize;

use super::args::RenderArgs;
use super::choices::Mode;
use super::frames::{self, Frames, Task};
use super::{interrupt, render};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct JobSpec {
    scene: PathBuf,
    output: PathBuf,
    frames: Option<String>,
    mode: Option<String>,
    width: Option<u32>,
    height: Option<u32>,
    spp: Option<u32>,
    seed: Option<u64>,
    #[serde(default)]
    set: Vec<String>,
}

/// One job: the command line it stands for.
struct Job {
    args: RenderArgs,
    scene: PathBuf,
    output: PathBuf,
}

pub fn render_manifest(args: &RenderArgs, path: &Path, quiet: bool) -> anyhow::Result<ExitCode> {
    let specs: Vec<JobSpec> = manifest::read_tables(path, "job")?;
    let dir = manifest::folder(path);
    let jobs: Vec<Job> = specs
        .into_iter()
        .enumerate()
        .map(|(i, spec)| job(spec, i, dir, path, args))
        .collect::<Result<_, _>>()?;
    refuse_shared_patterns(&jobs, path)?;
    let (index, count) = args.shard.unwrap_or((0, 1));
    // Everything this run renders is planned, and checked, before the first image.
    let mut planned: Vec<(usize, Vec<Task>)> = Vec::new();
    let mut files: BTreeMap<PathBuf, usize> = BTreeMap::new();
    for (i, job) in manifest::shard(&jobs, index, count) {
        let tasks = plan(job, i, path)?;
        for task in &tasks {
            let output = task.output.as_deref().expect("a job always has an output");
            for file in render::output_files(output, job.args.mode) {
                if let Some(j) = files.insert(file.clone(), i) {
                    return Err(invalid(
                        path,
                        format!("job[{i}].output"),
                        format!("writes {}, as job[{j}] does", file.display()),
                    )
                    .into());
                }
            }
        }
        planned.push((i, tasks));
    }
    let mut worst = ExitCode::SUCCESS;
    for (i, tasks) in &planned {
        let code = frames::run(tasks, &jobs[*i].args, quiet)?;
        if interrupt::interrupted() {
            return Ok(code);
        }
        if code != ExitCode::SUCCESS {
            worst = code;
        }
    }
    if !quiet {
        println!(
            "shard {index}/{count} of {}: {} of {} jobs",
            path.display(),
            planned.len(),
            jobs.len()
        );
    }
    Ok(worst)
}

/// The job's command line: the manifest's keys on top of `base` (the flags that every job
/// shares), its `set` before the command line's `--set`s.
fn job(
    spec: JobSpec,
    i: usize,
    dir: &Path,
    path: &Path,
    base: &RenderArgs,
) -> Result<Job, ManifestError> {
    let field = |key: &str| format!("job[{i}].{key}");
    let fail = |key: &str, message: String| invalid(path, field(key), message);
    let mode = match &spec.mode {
        None => Mode::Both,
        Some(m) => Mode::from_str(m, false)
            .map_err(|_| fail("mode", format!("`{m}` is not local, global or both")))?,
    };
    let frames = spec
        .frames
        .as_deref()
        .map(frames::parse_frames)
        .transpose()
        .map_err(|e| fail("frames", e))?;
    manifest::check_sides(path, &format!("job[{i}]"), spec.width, spec.height)?;
    let mut set = Vec::with_capacity(spec.set.len() + base.set.set.len());
    for (k, text) in spec.set.iter().enumerate() {
        let o: SceneOverride = text
            .parse()
            .map_err(|e: String| fail(&format!("set[{k}]"), e))?;
        set.push(o);
    }
    set.extend(base.set.set.iter().cloned());
    let output = dir.join(&spec.output);
    FileFormat::from_path(&output).map_err(|e| fail("output", e.to_string()))?;
    let scene = dir.join(&spec.scene);
    let mut args = base.clone();
    args.scene = Some(scene.clone());
    args.output = Some(output.clone());
    args.frames = frames;
    args.mode = mode;
    args.width = spec.width;
    args.height = spec.height;
    args.sampling.spp = spec.spp;
    args.path.seed = spec.seed;
    args.set.set = set;
    args.manifest = None;
    args.shard = None;
    Ok(Job {
        args,
        scene,
        output,
    })
}

/// The images of one job, loaded and checked; an error names the job's key it comes from.
fn plan(job: &Job, i: usize, path: &Path) -> anyhow::Result<Vec<Task>> {
    let wrap = |key: &str, e: anyhow::Error| -> anyhow::Error {
        invalid(path, format!("job[{i}].{key}"), super::error_message(&e)).into()
    };
    let pattern = frames::output_pattern(&job.args, false).map_err(|e| wrap("output", e))?;
    let scene = scene::load_scene_with(&job.scene, &job.args.set.set).map_err(|e| {
        let key = if matches!(e, SceneError::Override { .. }) {
            "set"
        } else {
            "scene"
        };
        wrap(key, e.into())
    })?;
    let scene = render::apply_flags(scene, &job.scene, &job.args).map_err(|e| wrap("scene", e))?;
    frames::scene_tasks(scene, &job.scene, &job.args, pattern.as_deref())
        .map_err(|e| wrap("frames", e))
}

/// Two jobs of one output pattern that must write the same file, refused across the whole
/// manifest (whichever shards they fall in): the same pattern, unless `{scene}` tells two
/// scene files apart or their frame ranges are disjoint. (Two scenes of one name under
/// `{scene}` are found when a run plans them.)
fn refuse_shared_patterns(jobs: &[Job], path: &Path) -> Result<(), ManifestError> {
    for (i, a) in jobs.iter().enumerate() {
        for (j, b) in jobs[..i].iter().enumerate() {
            let same_pattern = a.output == b.output
                && (a.scene == b.scene || !a.output.to_string_lossy().contains("{scene}"));
            if same_pattern && frames_overlap(a.args.frames, b.args.frames) {
                return Err(invalid(
                    path,
                    format!("job[{i}].output"),
                    format!(
                        "{} is job[{j}]'s output too: one would overwrite the other",
                        a.output.display()
                    ),
                ));
            }
        }
    }
    Ok(())
}

fn frames_overlap(a: Option<Frames>, b: Option<Frames>) -> bool {
    match (a, b) {
        (Some(Frames::Range(a0, a1)), Some(Frames::Range(b0, b1))) => a0 < b1 && b0 < a1,
        _ => true,
    }
}
