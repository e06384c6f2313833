//! Value parsers shared by the subcommands, and usage errors raised after parsing.
//!
//! A bad value on the command line is a usage error (exit 2 with clap's usage message), never a
//! renderer error that blames the scene file. Single values are refused by the parsers here;
//! combinations that depend on a value (`--color-format rgba8 --hdr`) or on the scene
//! (`--spp 0` with no time budget anywhere) are refused by [`usage_error`], which builds the
//! same kind of error through clap so that it prints the subcommand's usage and exits 2.

use std::ffi::OsString;
use std::time::Duration;

use clap::CommandFactory;
use clap::builder::{RangedU64ValueParser, TypedValueParser};
use clap::error::{ContextKind, ContextValue, ErrorKind};

use super::Cli;
use illum::scene::Scene;
use illum::scene::validate::{MAX_IMAGE_PIXELS, MAX_IMAGE_SIDE};
use illum::trace::TraceOptions;

/// The most `--threads` accepted (the library caps the pool at the machine's cores).
pub const MAX_THREADS: u64 = 4096;

/// `--width` / `--height`: 1 ..= the largest side a scene may have.
pub fn image_side() -> impl TypedValueParser<Value = u32> {
    RangedU64ValueParser::<u32>::new().range(1..=u64::from(MAX_IMAGE_SIDE))
}

/// `--threads`: 1 ..= [`MAX_THREADS`].
pub fn threads() -> impl TypedValueParser<Value = usize> {
    RangedU64ValueParser::<usize>::new().range(1..=MAX_THREADS)
}

/// A count that must be at least 1 (`--max-depth`, `--max-spp`, ...).
pub fn at_least_one() -> impl TypedValueParser<Value = u32> {
    RangedU64ValueParser::<u32>::new().range(1..=u64::from(u32::MAX))
}

fn number<T: std::str::FromStr + Into<f64> + Copy>(s: &str) -> Result<(T, f64), String> {
    let x: T = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number"))?;
    let wide: f64 = x.into();
    if !wide.is_finite() {
        return Err(format!("`{s}` is not a finite number"));
    }
    Ok((x, wide))
}

/// A finite number greater than 0 (`--target-error`).
pub fn positive_f64(s: &str) -> Result<f64, String> {
    let (x, _) = number::<f64>(s)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err(format!("`{s}` must be a finite number greater than 0"))
    }
}

/// A finite number greater than 0 that fits an `f32` (`--clamp-fireflies`, `--adaptive`).
pub fn positive_f32(s: &str) -> Result<f32, String> {
    let (x, _) = number::<f32>(s)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err(format!("`{s}` must be a finite number greater than 0"))
    }
}

/// Any finite `f32`, negative included (`--exposure`).
pub fn finite_f32(s: &str) -> Result<f32, String> {
    number::<f32>(s).map(|(x, _)| x)
}

/// A finite number of at least 0 (`check --threshold`: 0 asks for an exact match).
pub fn non_negative_f64(s: &str) -> Result<f64, String> {
    let (x, _) = number::<f64>(s)?;
    if x >= 0.0 {
        Ok(x)
    } else {
        Err(format!("`{s}` must be a finite number of at least 0"))
    }
}

/// A duration longer than zero, as humantime writes them (`30s`, `2m`, `500ms`).
/// `A..B` with A < B: a range of sample indices.
pub fn sample_range(s: &str) -> Result<(u32, u32), String> {
    let (a, b) = s
        .split_once("..")
        .ok_or_else(|| format!("`{s}` is not a range A..B (e.g. 0..64)"))?;
    let num = |t: &str| {
        t.trim()
            .parse::<u32>()
            .map_err(|_| format!("`{t}` in `{s}` is not a whole number"))
    };
    let (a, b) = (num(a)?, num(b)?);
    if a >= b {
        return Err(format!("`{s}` is empty: the start must be below the end"));
    }
    Ok((a, b))
}

/// `I/N` with I < N: one of N parts, 0-based.
pub fn tile(s: &str) -> Result<(u32, u32), String> {
    let (i, n) = s
        .split_once('/')
        .ok_or_else(|| format!("`{s}` is not I/N (e.g. 0/4, 0-based)"))?;
    let num = |t: &str| {
        t.trim()
            .parse::<u32>()
            .map_err(|_| format!("`{t}` in `{s}` is not a whole number"))
    };
    let (i, n) = (num(i)?, num(n)?);
    if i >= n {
        return Err(format!(
            "`{s}`: the index must be below the count (0-based)"
        ));
    }
    Ok((i, n))
}

pub fn positive_duration(s: &str) -> Result<Duration, String> {
    let d = humantime::parse_duration(s).map_err(|e| format!("`{s}`: {e}"))?;
    if d.is_zero() {
        Err(format!("`{s}` is no time at all: give a duration above 0"))
    } else {
        Ok(d)
    }
}

/// A usage error of subcommand `sub` (`None`: the bare command), printed by clap with that
/// subcommand's usage line; `main` exits with it (status 2).
pub fn usage_error(
    sub: Option<&str>,
    kind: ErrorKind,
    message: impl std::fmt::Display,
) -> clap::Error {
    let mut cmd = Cli::command();
    // Building sets the subcommands' bin names (`illum render`) that the usage line shows.
    cmd.build();
    let cmd = match sub.and_then(|s| cmd.find_subcommand_mut(s)) {
        Some(sub) => sub.clone(),
        None => cmd,
    };
    let mut cmd = cmd;
    cmd.error(kind, message)
}

/// clap's errors for a bad value leave out the usage line that its other usage errors show; this
/// adds the one of the subcommand the value was given to (the first of `args`, the process's
/// arguments, that names a subcommand).
pub fn with_usage(mut e: clap::Error, args: impl IntoIterator<Item = OsString>) -> clap::Error {
    let bad_value = matches!(
        e.kind(),
        ErrorKind::ValueValidation | ErrorKind::InvalidValue
    );
    if !bad_value || e.get(ContextKind::Usage).is_some() {
        return e;
    }
    let mut cmd = Cli::command();
    cmd.build();
    let names: Vec<String> = cmd
        .get_subcommands()
        .map(|s| s.get_name().to_owned())
        .collect();
    let sub = args.into_iter().skip(1).find_map(|a| {
        a.to_str()
            .filter(|a| names.iter().any(|n| n == a))
            .map(String::from)
    });
    let usage = match sub.as_deref().and_then(|s| cmd.find_subcommand_mut(s)) {
        Some(sub) => sub.render_usage(),
        None => cmd.render_usage(),
    };
    e.insert(ContextKind::Usage, ContextValue::StyledStr(usage));
    e
}

/// The other side of an image whose one side is `given` in place of the scene's `scene_given`,
/// keeping the scene's aspect ratio: `round(given · scene_other / scene_given)` (halves round
/// up), at least 1. Exact in integers; a 384x256 scene at width 256 is 256x171.
pub fn keep_aspect(given: u32, scene_given: u32, scene_other: u32) -> u64 {
    let (g, sg, so) = (
        u64::from(given),
        u64::from(scene_given.max(1)),
        u64::from(scene_other),
    );
    ((2 * g * so + sg) / (2 * sg)).max(1)
}

/// Puts `--width` / `--height` into the scene, refusing (as a usage error) a size whose pixel
/// count is beyond what a scene may have; each side alone was checked by [`image_side`]. With
/// one of them given, the other follows the scene's aspect ratio ([`keep_aspect`]).
pub fn apply_size(
    sub: &str,
    scene: &mut Scene,
    width: Option<u32>,
    height: Option<u32>,
) -> Result<(), clap::Error> {
    let s = &mut scene.settings;
    let (w, h) = match (width, height) {
        (None, None) => return Ok(()),
        (Some(w), Some(h)) => (w, h),
        (Some(w), None) => (w, derived_side(sub, "--height", w, s.width, s.height)?),
        (None, Some(h)) => (derived_side(sub, "--width", h, s.height, s.width)?, h),
    };
    if u64::from(w) * u64::from(h) > MAX_IMAGE_PIXELS {
        let side = |flag: &str, v: u32, given: bool| {
            if given {
                format!("{flag} {v}")
            } else {
                format!("{v} (the scene's aspect ratio)")
            }
        };
        return Err(usage_error(
            Some(sub),
            ErrorKind::ValueValidation,
            format!(
                "{} by {} is {} pixels, more than the {MAX_IMAGE_PIXELS} an image may have",
                side("--width", w, width.is_some()),
                side("--height", h, height.is_some()),
                u64::from(w) * u64::from(h)
            ),
        ));
    }
    (s.width, s.height) = (w, h);
    Ok(())
}

/// [`keep_aspect`], refused as a usage error when the side it gives is larger than a side may be.
fn derived_side(
    sub: &str,
    flag: &str,
    given: u32,
    scene_given: u32,
    scene_other: u32,
) -> Result<u32, clap::Error> {
    let side = keep_aspect(given, scene_given, scene_other);
    u32::try_from(side)
        .ok()
        .filter(|&v| v <= MAX_IMAGE_SIDE)
        .ok_or_else(|| {
            usage_error(
                Some(sub),
                ErrorKind::ValueValidation,
                format!(
                    "keeping the scene's {scene_given}:{scene_other} aspect ratio makes {flag} \
                     {side}, more than the {MAX_IMAGE_SIDE} a side may have: give {flag} too"
                ),
            )
        })
}

/// Refuses path-tracer options that cannot run, as the command line and the scene file together
/// give them: `spp` 0 ("no limit") with neither a time budget nor a target error, and
/// `--distribute` with fewer than 2 samples per pixel to share out.
pub fn check_budget(sub: &str, opts: &TraceOptions) -> Result<(), clap::Error> {
    if opts.spp == 0 && opts.time_budget.is_none() && opts.target_error.is_none() {
        return Err(usage_error(
            Some(sub),
            ErrorKind::ArgumentConflict,
            "--spp 0 means no sample limit, and neither the command line nor the scene gives \
             another way to stop: add --time or --target-error",
        ));
    }
    if opts.distribute && opts.spp < 2 {
        return Err(usage_error(
            Some(sub),
            ErrorKind::ArgumentConflict,
            format!(
                "--distribute shares out a mean number of samples per pixel: it needs --spp 2 or \
                 more, not {}",
                opts.spp
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use super::*;

    #[test]
    fn floats_refuse_nan_infinity_and_out_of_range_values() {
        for bad in ["nan", "NaN", "inf", "-inf", "1e39", "x", ""] {
            assert!(positive_f32(bad).is_err(), "{bad}");
            assert!(finite_f32(bad).is_err(), "{bad}");
        }
        for bad in ["nan", "inf", "0", "-1", "-0"] {
            assert!(positive_f64(bad).is_err(), "{bad}");
        }
        assert_eq!(positive_f64("0.01"), Ok(0.01));
        assert_eq!(positive_f32("1e-30"), Ok(1e-30));
        assert_eq!(finite_f32("-2.5"), Ok(-2.5));
        assert_eq!(non_negative_f64("0"), Ok(0.0));
        assert!(non_negative_f64("-0.1").is_err());
        assert!(non_negative_f64("nan").is_err());
    }

    #[test]
    fn durations_must_be_longer_than_zero() {
        assert!(positive_duration("0s").is_err());
        assert!(positive_duration("soon").is_err());
        assert_eq!(positive_duration("2m"), Ok(Duration::from_secs(120)));
    }

    #[test]
    fn the_path_tracer_needs_a_stopping_rule_and_samples_to_share() {
        let scene = illum::scene::default_scene();
        let base = TraceOptions::from_scene(&scene);
        let with = |f: &dyn Fn(&mut TraceOptions)| {
            let mut o = base.clone();
            f(&mut o);
            check_budget("render", &o)
        };
        assert!(with(&|_| {}).is_ok());
        assert!(with(&|o| o.spp = 0).is_err());
        assert!(with(&|o| (o.spp, o.time_budget) = (0, Some(Duration::from_secs(1)))).is_ok());
        assert!(with(&|o| (o.spp, o.target_error) = (0, Some(0.01))).is_ok());
        assert!(with(&|o| (o.spp, o.distribute) = (1, true)).is_err());
        assert!(with(&|o| (o.spp, o.distribute) = (2, true)).is_ok());
    }

    #[test]
    fn a_size_over_the_pixel_limit_names_the_flags() {
        let mut scene = illum::scene::default_scene();
        let e = apply_size("render", &mut scene, Some(16384), Some(8192)).unwrap_err();
        let text = e.render().to_string();
        assert!(text.contains("--width 16384 by --height 8192"), "{text}");
        assert_eq!(e.exit_code(), 2);
        // Width alone keeps the default scene's 1:1 ratio: 16384 x 16384 is over the limit.
        let e = apply_size("render", &mut scene, Some(16384), None).unwrap_err();
        let text = e.render().to_string();
        assert!(
            text.contains("--width 16384 by 16384 (the scene's aspect ratio)"),
            "{text}"
        );
        apply_size("render", &mut scene, Some(64), Some(32)).unwrap();
        assert_eq!((scene.settings.width, scene.settings.height), (64, 32));
    }

    #[test]
    fn one_side_alone_keeps_the_scenes_aspect_ratio() {
        // 256 · 256 / 384 = 170.67 rounds to 171; 100 · 384 / 256 = 150 exactly.
        assert_eq!(keep_aspect(256, 384, 256), 171);
        assert_eq!(keep_aspect(100, 256, 384), 150);
        // Halves round up: 3 · 1 / 2 = 1.5 -> 2; never below 1.
        assert_eq!(keep_aspect(3, 2, 1), 2);
        assert_eq!(keep_aspect(1, 1000, 1), 1);
        let mut scene = illum::scene::default_scene();
        (scene.settings.width, scene.settings.height) = (384, 256);
        apply_size("render", &mut scene, None, Some(64)).unwrap();
        assert_eq!((scene.settings.width, scene.settings.height), (96, 64));
        // A tall scene at the largest width would need a height beyond any side.
        (scene.settings.width, scene.settings.height) = (16, 32);
        let e = apply_size("render", &mut scene, Some(MAX_IMAGE_SIDE), None).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(e.render().to_string().contains("give --height too"));
    }

    #[test]
    fn bad_values_get_the_usage_line_of_their_subcommand() {
        let argv = ["illum", "-v", "render", "s.toml", "--threads", "0"];
        let e = Cli::try_parse_from(argv).unwrap_err();
        assert!(
            !e.render().to_string().contains("Usage:"),
            "clap's own text"
        );
        let e = with_usage(e, argv.map(OsString::from));
        assert_eq!(e.exit_code(), 2);
        let text = e.render().to_string();
        assert!(text.contains("Usage: illum render"), "{text}");
        assert!(text.contains("1..=4096"), "{text}");
        // Help is not an error and stays as it is.
        let e = Cli::try_parse_from(["illum", "--help"]).unwrap_err();
        assert_eq!(with_usage(e, []).exit_code(), 0);
    }

    #[test]
    fn usage_errors_show_the_subcommand_usage_and_exit_2() {
        let e = usage_error(Some("render"), ErrorKind::ArgumentConflict, "no");
        assert_eq!(e.exit_code(), 2);
        let text = e.render().to_string();
        assert!(text.contains("Usage: illum render"), "{text}");
    }
}
