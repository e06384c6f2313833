//! `illum render A.toml B.toml ...` (several scenes, one after another) and `illum render
//! SCENE --frames A..B` (the frames of the scene's `[animation]`): each image is an independent
//! task, rendered exactly as `illum render` renders one scene with that frame's camera.
//!
//! Output names come from `-o`: a run of `#` is the frame number, zero-padded to the run's
//! length (`out/frame-####.png` → `out/frame-0002.png`), and `{scene}` the scene's name. With
//! `--mode both`, `-local` / `-global` go before the extension as for one image. Everything
//! (scenes, ranges, names) is checked before the first image renders.

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::error::ErrorKind;
use illum::scene::Scene;

use super::args::RenderArgs;
use super::{interrupt, render, values};

/// `--frames A..B` (half-open: frames A to B−1, as `--samples`) or `--frames all` (the
/// scene's `first_frame .. first_frame + frame_count`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Frames {
    All,
    Range(u32, u32),
}

pub fn parse_frames(s: &str) -> Result<Frames, String> {
    if s == "all" {
        return Ok(Frames::All);
    }
    values::sample_range(s)
        .map(|(a, b)| Frames::Range(a, b))
        .map_err(|e| format!("{e}, or `all`"))
}

fn refuse(message: String) -> anyhow::Error {
    values::usage_error(Some("render"), ErrorKind::ArgumentConflict, message).into()
}

/// One image to render: a scene (with its frame's camera) and where it goes.
pub(super) struct Task {
    pub scene: Scene,
    pub output: Option<PathBuf>,
    pub default_name: String,
}

/// Renders every scene of the command line, and with `--frames` every frame of each; the exit
/// status is the worst of them.
pub fn render_batch(args: &RenderArgs, quiet: bool) -> anyhow::Result<ExitCode> {
    let paths: Vec<&Path> = args
        .scene
        .iter()
        .chain(&args.more_scenes)
        .map(PathBuf::as_path)
        .collect();
    let pattern = output_pattern(args, paths.len() > 1)?;
    let mut tasks = Vec::new();
    let mut names = BTreeMap::new();
    for path in &paths {
        let scene = render::load(path, args)?;
        if let Some(other) = names.insert(scene.name.clone(), *path) {
            return Err(refuse(format!(
                "{} and {} are both named `{}`: their images would overwrite each other (give \
                 one a `name =`)",
                other.display(),
                path.display(),
                scene.name
            )));
        }
        tasks.extend(scene_tasks(scene, path, args, pattern.as_deref())?);
    }
    run(&tasks, args, quiet)
}

/// Renders `tasks` with `args`'s options, one after another; the exit status is the worst.
pub(super) fn run(tasks: &[Task], args: &RenderArgs, quiet: bool) -> anyhow::Result<ExitCode> {
    let mut status = ExitCode::SUCCESS;
    for task in tasks {
        if interrupt::interrupted() {
            eprintln!("illum: interrupted: the remaining images are not rendered");
            return Ok(ExitCode::from(interrupt::EXIT_INTERRUPTED as u8));
        }
        let code = render::render_scene(
            &task.scene,
            args,
            task.output.as_deref(),
            &task.default_name,
            quiet,
        )?;
        if code != ExitCode::SUCCESS {
            status = code;
        }
    }
    Ok(status)
}

/// The images of one scene: itself, or with `--frames` one per frame.
pub(super) fn scene_tasks(
    scene: Scene,
    path: &Path,
    args: &RenderArgs,
    pattern: Option<&str>,
) -> anyhow::Result<Vec<Task>> {
    let name_of = |frame: Option<u32>| {
        let mut name = scene.name.clone();
        if let Some(f) = frame {
            name.push_str(&format!("-{f:04}"));
        }
        name
    };
    let output = |frame: Option<u32>| pattern.map(|p| PathBuf::from(fill(p, &scene.name, frame)));
    let Some(frames) = args.frames else {
        return Ok(vec![Task {
            output: output(None),
            default_name: name_of(None),
            scene: scene.clone(),
        }]);
    };
    let range = frame_range(&scene, path, frames)?;
    let animation = scene.animation.clone().expect("frame_range checked it");
    Ok(range
        .map(|f| Task {
            scene: Scene {
                camera: animation.camera_at(&scene.camera, f),
                ..scene.clone()
            },
            output: output(Some(f)),
            default_name: name_of(Some(f)),
        })
        .collect())
}

/// The frames `--frames` asks of this scene, within its animation's.
fn frame_range(scene: &Scene, path: &Path, frames: Frames) -> anyhow::Result<Range<u32>> {
    let Some(animation) = &scene.animation else {
        anyhow::bail!(
            "{}: `animation`: --frames renders a camera path, and the scene has no \
             [animation] table (docs/scene-format.md, \"Animation\")",
            path.display()
        );
    };
    let defined = animation.frames();
    let range = match frames {
        Frames::All => defined.clone(),
        Frames::Range(a, b) => a..b,
    };
    if range.start < defined.start || range.end > defined.end {
        anyhow::bail!(
            "{}: `animation.frame_count`: --frames {}..{} goes outside the scene's frames {}..{} \
             (first_frame {}, frame_count {})",
            path.display(),
            range.start,
            range.end,
            defined.start,
            defined.end,
            animation.first_frame,
            animation.frame_count
        );
    }
    Ok(range)
}

/// `-o` as a pattern, checked: with `--frames` it needs one run of `#` in the file name, with
/// several scenes `{scene}`.
pub(super) fn output_pattern(args: &RenderArgs, several: bool) -> anyhow::Result<Option<String>> {
    let Some(output) = &args.output else {
        return Ok(None);
    };
    let text = output
        .to_str()
        .ok_or_else(|| refuse(format!("-o {}: not UTF-8", output.display())))?;
    if args.frames.is_some() {
        let name = output.file_name().and_then(|n| n.to_str()).unwrap_or("");
        let runs = name
            .split(|c| c != '#')
            .filter(|run| !run.is_empty())
            .count();
        if runs != 1 || text.matches('#').count() != name.matches('#').count() {
            return Err(refuse(format!(
                "--frames writes one image a frame: -o needs one run of `#` in the file name \
                 for the frame number (e.g. out/frame-####.png), not {text}"
            )));
        }
    }
    if several && !text.contains("{scene}") {
        return Err(refuse(format!(
            "several scenes write several images: -o needs `{{scene}}` for the scene's name \
             (e.g. out/{{scene}}.png), not {text}"
        )));
    }
    Ok(Some(text.to_owned()))
}

/// `pattern` with `{scene}` replaced by `scene` and the run of `#` by the frame number,
/// zero-padded to the run's length.
fn fill(pattern: &str, scene: &str, frame: Option<u32>) -> String {
    let mut text = pattern.to_owned();
    // The `#`s first: a scene's name may hold one.
    if let (Some(f), Some(start)) = (frame, text.find('#')) {
        let end = start + text[start..].chars().take_while(|&c| c == '#').count();
        text = format!(
            "{}{f:0width$}{}",
            &text[..start],
            &text[end..],
            width = end - start
        );
    }
    text.replace("{scene}", scene)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hash_run_is_the_zero_padded_frame_number() {
        assert_eq!(
            fill("out/frame-####.png", "x", Some(2)),
            "out/frame-0002.png"
        );
        assert_eq!(fill("out/f#.exr", "x", Some(12)), "out/f12.exr");
        assert_eq!(fill("a/{scene}-###.png", "cbox", Some(7)), "a/cbox-007.png");
        assert_eq!(fill("a/{scene}.png", "cbox", None), "a/cbox.png");
    }

    #[test]
    fn frames_are_a_half_open_range_or_all() {
        assert_eq!(parse_frames("2..4"), Ok(Frames::Range(2, 4)));
        assert_eq!(parse_frames("all"), Ok(Frames::All));
        assert!(parse_frames("4..4").is_err());
        assert!(parse_frames("3").is_err());
    }
}
