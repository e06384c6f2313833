//! Progressive rendering: passes over row tiles in parallel (rayon), each pass adding samples
//! `[s₀, s₁)` to every unconverged pixel; stopping checks between passes, and cancellation
//! (Ctrl-C) also between the eight-sample packets inside a pass.
//!
//! Pass boundaries fall on powers of two and finally `spp` (so each pass completes a stratified
//! prefix of the low-discrepancy sequence, and the film's running value is the canonical sum of
//! [`super::sums`], which a merge of shards reproduces bit for bit); with a time budget a pass
//! is shortened to what fits in the time left (deterministic still, but not canonical). The first pass takes 8 samples; with a
//! time budget it takes 1, so that a budget too short for 8 still gives an image. Within a
//! tile the samples stream through the SIMD lanes pixel after pixel ([`Paths::trace_jobs`]),
//! so a pass of any length keeps the lanes busy. With error-driven allocation
//! ([`TraceOptions::distribute`]) the passes stop at a power of two near half the budget and
//! one last pass gives each pixel its planned share of the rest.
//!
//! A cancelled pass leaves each pixel with the samples it finished: a pixel's samples are
//! traced in index order, so they stay a contiguous prefix `0..n` (deterministic, and what a
//! later pass or merge would continue from), and its mean is over its own count.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use rayon::prelude::*;

use super::allocate::{mark_converged, plan};
use super::camera::Camera;
use super::film::{Film, FilmLayers, Tile};
use super::geometry::Geometry;
use super::lights::Lights;
use super::memory::{self, MemoryNeed};
use super::pass::Pass;
use super::paths::Paths;
use super::progress::{Goal, Progress};
use super::shape::GeometryCache;
use super::{GlobalRender, StopReason, TraceError, TraceOptions, TraceStats};
use crate::scene::Scene;

/// Rows per parallel work item.
pub(super) const TILE_ROWS: usize = 2;
/// Adaptive sampling decides from this many samples on.
const ADAPTIVE_MIN_SPP: u32 = 16;

fn validate(scene: &Scene, opts: &TraceOptions) -> Result<(), TraceError> {
    let bad = |option, message: &str| {
        Err(TraceError::Invalid {
            option,
            message: message.to_string(),
        })
    };
    let s = &scene.settings;
    if s.width == 0 || s.height == 0 {
        return bad("width/height", "the image must have at least one pixel");
    }
    if opts.max_depth == 0 {
        return bad(
            "max_depth",
            "must be at least 1 (1 = emitters seen directly)",
        );
    }
    if opts.spp == 0 && opts.time_budget.is_none() && opts.target_error.is_none() {
        return bad(
            "spp",
            "0 means no limit: give a time budget or a target error",
        );
    }
    if let Some(c) = opts.clamp
        && (c.is_nan() || c <= 0.0)
    {
        return bad("clamp", "must be positive");
    }
    if let Some(e) = opts.target_error
        && (e.is_nan() || e <= 0.0)
    {
        return bad("target_error", "must be positive");
    }
    if opts.distribute && opts.spp < 2 {
        return bad(
            "distribute",
            "needs a sample count (spp) of at least 2 to share out",
        );
    }
    if opts.threads == Some(0) {
        return bad("threads", "must be at least 1");
    }
    Ok(())
}

/// What the film keeps for `opts`.
fn film_layers(opts: &TraceOptions) -> FilmLayers {
    FilmLayers {
        sum_sq: opts.layers || opts.distribute,
        aovs: opts.layers,
    }
}

/// Renders `scene` with global illumination. The BVH is built here, so nothing is spent on the
/// tracer unless it is asked for. A render that needs more memory than the process can have is
/// refused before anything is allocated ([`TraceError::Memory`]).
pub fn render(scene: &Scene, opts: &TraceOptions) -> Result<GlobalRender, TraceError> {
    render_cached(scene, opts, &mut GeometryCache::default())
}

/// [`render`] for a caller that renders one scene again and again (the viewer's progressive
/// stages, and every camera, light, material or shading change): the triangles and BVH are
/// `cache`'s when `scene` has the meshes (the same `Arc`s) and transforms of the last render
/// through it, and are built and kept there otherwise. The image is the one [`render`] makes
/// of `scene`, bit for bit.
pub fn render_cached(
    scene: &Scene,
    opts: &TraceOptions,
    cache: &mut GeometryCache,
) -> Result<GlobalRender, TraceError> {
    validate(scene, opts)?;
    let (w, h) = (scene.settings.width, scene.settings.height);
    let extra = if opts.adaptive.is_some() { 1 } else { 0 } + if opts.distribute { 4 } else { 0 };
    let need = MemoryNeed::of(
        w,
        h,
        film_layers(opts),
        extra,
        scene.features().triangle_count,
    );
    memory::check(w, h, &need, memory::available())?;
    let start = Instant::now();
    let threads = worker_threads(opts.threads);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()?;
    pool.install(|| {
        let (geo, built) = cache.geometry(scene)?;
        // Cancelled during the build: no film of every layer to allocate for nothing.
        if is_set(opts.cancel.as_deref()) && !opts.image_if_cancelled {
            return Err(TraceError::Cancelled);
        }
        render_in_pool(scene, &geo, built, start, opts)
    })
}

/// The worker count asked for, capped at the cores this process may use: more threads make
/// no image different and only slow the BVH build (9 s at 1000 threads on two cores).
pub(super) fn worker_threads(asked: Option<usize>) -> Option<usize> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    asked.map(|t| {
        if t > cores {
            log::warn!("path tracer: {t} threads asked for, {cores} used (the cores available)");
        }
        t.min(cores)
    })
}

fn next_pass_end(done: u32, first: u32) -> u32 {
    if done == 0 {
        first
    } else {
        // Powers of two, so that the film's running value is the canonical sum.
        done.saturating_mul(2)
    }
}

/// Whether `flag` is set.
pub(super) fn is_set(flag: Option<&AtomicBool>) -> bool {
    flag.is_some_and(|c| c.load(Ordering::Relaxed))
}

/// The render of `scene` over its geometry `geo` (its BVH `built` for this render, at
/// `start`).
fn render_in_pool(
    scene: &Scene,
    geo: &Geometry,
    built: bool,
    start: Instant,
    opts: &TraceOptions,
) -> Result<GlobalRender, TraceError> {
    let cancel = opts.cancel.as_deref();
    let lights = Lights::new(scene, geo);
    let tracer = Paths::new(
        scene,
        geo,
        &lights,
        opts.max_depth,
        opts.keep_ambient,
        opts.lanes,
    );
    let camera = Camera::new(scene);
    let (w, h) = (scene.settings.width, scene.settings.height);
    let alpha_miss = scene.settings.background.w;
    let layers = film_layers(opts);
    let mut film = Film::new(w, h, layers).ok_or_else(|| TraceError::Memory {
        message: format!(
            "the {w}x{h} film ({} bytes a pixel) could not be allocated",
            layers.film_bytes()
        ),
    })?;
    // Pixels adaptive sampling has stopped; empty without it.
    let mut converged = vec![
        false;
        if opts.adaptive.is_some() {
            film.pixels.len()
        } else {
            0
        }
    ];
    // Per-pixel sample targets once error-driven allocation has planned them.
    let mut planned: Option<Vec<u32>> = None;
    let base = if opts.distribute && opts.spp >= 2 {
        1u32 << (opts.spp / 2).ilog2()
    } else {
        opts.spp
    };
    let pixels = w as u64 * h as u64;
    let progress = Progress::new(opts.progress, Goal::new(opts.spp, pixels, opts.time_budget));
    let first_pass = if opts.time_budget.is_some() { 1 } else { 8 };

    log::info!(
        "path tracer: scene and BVH ready in {:.3} s; rendering {w}x{h}",
        start.elapsed().as_secs_f64()
    );
    let render_start = Instant::now();
    let setup_time = render_start - start;
    let (mut done, mut passes, mut rays, mut paths, mut dropped) = (0u32, 0u32, 0u64, 0u64, 0u64);
    let stop = loop {
        if is_set(cancel) {
            break StopReason::Cancelled;
        }
        let fit = opts.time_budget.and_then(|budget| {
            samples_that_fit(budget, start.elapsed(), render_start.elapsed(), done)
        });
        let Some((end, distributing)) = pass_end(done, first_pass, base, opts.spp, fit) else {
            break StopReason::TimeBudget;
        };
        if distributing {
            // Shares out what the time left allows, when that is less than `spp`.
            planned = Some(plan(&film, base, end));
        }
        let row = w as usize * TILE_ROWS;
        let planned_ref = planned.as_deref();
        let mut conv_tiles = converged.chunks(row);
        let work: Vec<(Tile, Option<&[bool]>)> = film
            .tiles(row)
            .into_iter()
            .map(|t| (t, conv_tiles.next()))
            .collect();
        let pass = Pass {
            tracer: &tracer,
            camera: &camera,
            opts,
            width: w as usize,
            done,
            end,
            planned: planned_ref,
        };
        let (r, p, d) = work
            .into_par_iter()
            // One tile a task: with error-driven allocation tiles differ a lot in cost.
            .with_max_len(1)
            .map(|(mut tile, conv)| {
                let done = pass.tile(&mut tile, conv);
                progress.add(done.1);
                done
            })
            .reduce(|| (0, 0, 0), |a, b| (a.0 + b.0, a.1 + b.1, a.2 + b.2));
        rays += r;
        paths += p;
        dropped += d;
        passes += 1;
        if is_set(cancel) {
            // Some pixels may have stopped short of `end`: the film holds their own counts.
            break StopReason::Cancelled;
        }
        done = end;
        let err = film.relative_error();
        let secs = render_start.elapsed().as_secs_f64().max(1e-9);
        progress.pass_done(done, rays as f64 / secs, err);
        if let Some(thr) = opts.adaptive
            && done >= ADAPTIVE_MIN_SPP
        {
            mark_converged(&film.pixels, &mut converged, thr);
        }
        if opts.target_error.is_some_and(|t| err <= t) {
            break StopReason::TargetError;
        }
        if opts.spp > 0 && done >= opts.spp {
            break StopReason::Spp;
        }
        if planned.is_some() {
            // The shared-out pass is the last; it ended early only for the time budget.
            break StopReason::TimeBudget;
        }
        if opts.time_budget.is_some_and(|b| start.elapsed() >= b) {
            break StopReason::TimeBudget;
        }
        if opts.adaptive.is_some() && converged.iter().all(|&c| c) {
            break StopReason::Converged;
        }
    };
    progress.finish();
    if stop == StopReason::Cancelled && !opts.image_if_cancelled {
        return Err(TraceError::Cancelled);
    }
    if dropped > 0 {
        log::warn!("path tracer dropped {dropped} NaN/Inf samples");
    }
    let (spp_min, spp_max, spp_mean) = film.spp_range();
    let rel_error = film.relative_error();
    let trace_time = render_start.elapsed();
    let trace_secs = trace_time.as_secs_f64().max(1e-9);
    let rendered = film.into_rendered(alpha_miss, scene.camera.view().as_dmat4());
    Ok(GlobalRender {
        rendered,
        stats: TraceStats {
            spp_min,
            spp_max,
            spp_mean,
            passes,
            time: start.elapsed(),
            build_time: if built {
                geo.accel.build_time
            } else {
                Duration::ZERO
            },
            setup_time,
            trace_time,
            triangles: geo.accel.triangle_count(),
            bvh_bytes: geo.accel.memory_bytes(),
            rays,
            rays_per_s: rays as f64 / trace_secs,
            paths,
            dropped_samples: dropped,
            rel_error,
            stop,
            lanes: tracer.uses_lanes(),
        },
    })
}

/// Whole samples of every pixel that the time left of `budget` allows at the pace so far
/// (`traced` spent on `done` samples a pixel); `None` before the first pass, when there is no
/// pace yet. Saturates at `u32::MAX`: a huge budget limits nothing.
fn samples_that_fit(
    budget: Duration,
    elapsed: Duration,
    traced: Duration,
    done: u32,
) -> Option<u32> {
    if done == 0 {
        return None;
    }
    let left = budget.saturating_sub(elapsed).as_secs_f64();
    let per_spp = traced.as_secs_f64() / done as f64;
    // `as` saturates: a budget of years at nanoseconds a sample gives u32::MAX.
    Some((left / per_spp.max(1e-9)).floor() as u32)
}

/// Where the next pass ends, given `done` samples a pixel, the first pass's length `first`, the
/// uniform phase's end `base` (`spp` unless distributing), `spp` (0 = no limit) and the samples
/// a pixel that the time left allows (`fit`, with a time budget); and whether it is the
/// shared-out pass. `None` when no time is left. Never past `u32::MAX`, whatever `fit`.
fn pass_end(done: u32, first: u32, base: u32, spp: u32, fit: Option<u32>) -> Option<(u32, bool)> {
    let mut end = next_pass_end(done, first);
    if spp > 0 {
        end = end.min(base);
    }
    let distributing = done == base && base < spp;
    if distributing {
        end = spp;
    }
    if let Some(fit) = fit {
        if fit == 0 {
            return None;
        }
        end = end.min(done.saturating_add(fit));
    }
    Some((end, distributing))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Passes end on powers of two up to the first share (or up to `spp`), then one pass shares out the rest,
    /// or, with a time budget, only what the time left allows.
    #[test]
    fn the_shared_out_pass_keeps_to_the_time_left() {
        assert_eq!(pass_end(0, 1, 32, 64, None), Some((1, false)));
        assert_eq!(pass_end(16, 1, 32, 64, None), Some((32, false)));
        assert_eq!(pass_end(32, 1, 32, 64, None), Some((64, true)));
        assert_eq!(pass_end(32, 1, 32, 64, Some(10)), Some((42, true)));
        assert_eq!(pass_end(32, 1, 32, 64, Some(100)), Some((64, true)));
        assert_eq!(pass_end(32, 1, 32, 64, Some(0)), None);
        // Uniform sampling: base is spp, passes on powers of two and then spp.
        assert_eq!(pass_end(64, 1, 200, 200, None), Some((128, false)));
        assert_eq!(pass_end(128, 1, 200, 200, None), Some((200, false)));
        assert_eq!(pass_end(64, 1, 0, 0, Some(7)), Some((71, false)));
        // Without a time budget the first pass is eight samples, then powers of two again;
        // fewer where the sample count is lower.
        assert_eq!(pass_end(0, 8, 32, 64, None), Some((8, false)));
        assert_eq!(pass_end(8, 8, 32, 64, None), Some((16, false)));
        assert_eq!(pass_end(0, 8, 4, 4, None), Some((4, false)));
    }

    /// A budget that allows more samples than a u32 holds limits nothing: no overflow in
    /// `done + fit` (which wrapped, restarting the sample indices, or panicked), and the
    /// pass ends where it would without a budget.
    #[test]
    fn huge_budgets_do_not_overflow_the_pass_end() {
        let max = Some(u32::MAX);
        assert_eq!(pass_end(1, 1, 4, 4, max), Some((2, false)));
        assert_eq!(pass_end(2, 1, 4, 4, max), Some((4, false)));
        assert_eq!(pass_end(64, 1, 0, 0, max), Some((128, false)));
        assert_eq!(
            pass_end(u32::MAX - 10, 1, 0, 0, max),
            Some((u32::MAX, false))
        );
        assert_eq!(pass_end(32, 1, 32, 64, max), Some((64, true)));
        let year = Duration::from_secs(365 * 24 * 3600);
        let ms = Duration::from_millis(1);
        assert_eq!(samples_that_fit(Duration::MAX, ms, ms, 8), Some(u32::MAX));
        assert_eq!(samples_that_fit(year * 1000, ms, ms, 1), Some(u32::MAX));
        assert_eq!(
            samples_that_fit(Duration::from_secs(1), Duration::ZERO, ms * 250, 1),
            Some(4)
        );
        assert_eq!(samples_that_fit(ms, Duration::from_secs(2), ms, 4), Some(0));
        assert_eq!(samples_that_fit(Duration::MAX, ms, ms, 0), None);
    }

    /// Absurd thread counts are capped at the cores; a count within them is kept.
    #[test]
    fn worker_threads_are_capped_at_the_cores() {
        let cores = std::thread::available_parallelism().unwrap().get();
        assert_eq!(worker_threads(Some(100_000)), Some(cores));
        assert_eq!(worker_threads(Some(1)), Some(1));
        assert_eq!(worker_threads(None), None);
    }

    #[test]
    fn distributing_needs_samples_to_share() {
        let scene = Scene::default();
        let mut opts = TraceOptions::from_scene(&scene);
        opts.distribute = true;
        opts.spp = 1;
        let err = validate(&scene, &opts).expect_err("spp 1 has nothing to share");
        assert!(err.to_string().contains("distribute"), "{err}");
    }
}
