//! Progressive rendering: passes over row tiles in parallel (rayon), each pass adding samples
//! `[s₀, s₁)` to every unconverged pixel; stopping checks between passes.
//!
//! Pass boundaries fall on powers of two up to 64 spp (so each pass completes a stratified
//! prefix of the low-discrepancy sequence), then every 64 spp; with a time budget a pass is
//! shortened to what fits in the time left. The first pass takes 8 samples, so that every
//! pass can trace eight paths of a pixel at once; with a time budget it takes 1, so that a
//! budget too short for 8 still gives an image. With error-driven allocation
//! ([`TraceOptions::distribute`]) the passes stop at a power of two near half the budget and
//! one last pass gives each pixel its planned share of the rest.

use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use glam::Vec3;
use rayon::prelude::*;

use super::camera::Camera;
use super::film::{Film, Pixel};
use super::geometry::Geometry;
use super::integrator::{Integrator, PathSample};
use super::lights::{Lights, luminance};
use super::sampler::Sampler;
use super::{StopReason, TraceError, TraceOptions, TraceOutput, TraceStats};
use crate::scene::Scene;

/// Rows per parallel work item.
const TILE_ROWS: usize = 2;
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

/// Renders `scene` with global illumination. The BVH is built here, so nothing is spent on the
/// tracer unless it is asked for.
pub fn render(scene: &Scene, opts: &TraceOptions) -> Result<TraceOutput, TraceError> {
    validate(scene, opts)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.unwrap_or(0))
        .build()?;
    pool.install(|| render_in_pool(scene, opts))
}

fn next_pass_end(done: u32, first: u32) -> u32 {
    if done == 0 {
        first
    } else if done < 64 {
        done * 2
    } else {
        done + 64
    }
}

fn render_in_pool(scene: &Scene, opts: &TraceOptions) -> Result<TraceOutput, TraceError> {
    let start = Instant::now();
    let geo = Geometry::new(scene)?;
    let lights = Lights::new(scene, &geo);
    let integ = Integrator::new(
        scene,
        &geo,
        &lights,
        opts.max_depth,
        opts.keep_ambient,
        opts.lanes,
    );
    let camera = Camera::new(scene);
    let (w, h) = (scene.settings.width, scene.settings.height);
    let alpha_miss = scene.settings.background.w;
    let mut film = Film::new(w, h);
    let mut converged = vec![false; film.pixels.len()];
    // Per-pixel sample targets once error-driven allocation has planned them.
    let mut planned: Option<Vec<u32>> = None;
    let base = if opts.distribute && opts.spp >= 2 {
        1u32 << (opts.spp / 2).ilog2()
    } else {
        opts.spp
    };
    let bar = opts.progress.then(|| progress_bar(opts.spp));
    let first_pass = if opts.time_budget.is_some() { 1 } else { 8 };

    let render_start = Instant::now();
    let (mut done, mut passes, mut rays, mut paths, mut dropped) = (0u32, 0u32, 0u64, 0u64, 0u64);
    let stop = loop {
        // Whole samples of every pixel that the time left allows at the pace so far.
        let fit = match (opts.time_budget, done > 0) {
            (Some(budget), true) => {
                let left = budget.saturating_sub(start.elapsed()).as_secs_f64();
                let per_spp = render_start.elapsed().as_secs_f64() / done as f64;
                Some((left / per_spp.max(1e-9)).floor() as u32)
            }
            _ => None,
        };
        let Some((end, distributing)) = pass_end(done, first_pass, base, opts.spp, fit) else {
            break StopReason::TimeBudget;
        };
        if distributing {
            // Shares out what the time left allows, when that is less than `spp`.
            planned = Some(plan(&film.pixels, w as usize, base, end));
        }
        let row = w as usize * TILE_ROWS;
        let seed = opts.seed;
        let planned_ref = planned.as_deref();
        let (r, p, d) = film
            .pixels
            .par_chunks_mut(row)
            .zip(converged.par_chunks(row))
            .enumerate()
            // One tile a task: with error-driven allocation tiles differ a lot in cost.
            .with_max_len(1)
            .map(|(tile, (px, conv))| {
                let mut acc = (0u64, 0u64, 0u64);
                for (k, (pixel, &c)) in px.iter_mut().zip(conv).enumerate() {
                    if c {
                        continue;
                    }
                    let index = tile * row + k;
                    let (x, y) = ((index % w as usize) as u32, (index / w as usize) as u32);
                    let end = planned_ref.map_or(end, |t| t[index]);
                    let mut s = done;
                    while s < end {
                        let n = if end - s >= 8 { 8 } else { 1 };
                        let (rays, dropped) = samples(
                            &integ,
                            &camera,
                            pixel,
                            [x, y, index as u32, s],
                            n,
                            seed,
                            opts,
                            alpha_miss,
                        );
                        acc.0 += rays;
                        acc.1 += n as u64;
                        acc.2 += dropped;
                        s += n;
                    }
                }
                acc
            })
            .reduce(|| (0, 0, 0), |a, b| (a.0 + b.0, a.1 + b.1, a.2 + b.2));
        rays += r;
        paths += p;
        dropped += d;
        done = end;
        passes += 1;
        let err = film.relative_error();
        if let Some(bar) = &bar {
            let secs = render_start.elapsed().as_secs_f64().max(1e-9);
            bar.set_position(done as u64);
            bar.set_message(format!(
                "{:.1} Mrays/s, error {:.4}",
                rays as f64 / secs / 1e6,
                err
            ));
        }
        if let Some(thr) = opts.adaptive
            && done >= ADAPTIVE_MIN_SPP
        {
            mark_converged(&film.pixels, &mut converged, thr);
        }
        if opts
            .cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed))
        {
            break StopReason::Cancelled;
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
        if converged.iter().all(|&c| c) {
            break StopReason::Converged;
        }
    };
    if let Some(bar) = bar {
        bar.finish();
    }
    if dropped > 0 {
        log::warn!("path tracer dropped {dropped} NaN/Inf samples");
    }
    let (spp_min, spp_max, spp_mean) = film.spp_range();
    let time = start.elapsed();
    let trace_secs = render_start.elapsed().as_secs_f64().max(1e-9);
    Ok(TraceOutput {
        rendered: film.to_rendered(),
        stats: TraceStats {
            spp_min,
            spp_max,
            spp_mean,
            passes,
            time,
            build_time: geo.accel.build_time,
            triangles: geo.accel.triangle_count(),
            bvh_bytes: geo.accel.memory_bytes(),
            rays,
            rays_per_s: rays as f64 / trace_secs,
            paths,
            dropped_samples: dropped,
            rel_error: film.relative_error(),
            stop,
            lanes: integ.uses_lanes(),
        },
    })
}

/// Traces samples `s..s + n` (`n` is 1 or 8) of the pixel at `(x, y)` (linear index `index`)
/// into `pixel`; returns the rays cast and the samples dropped as non-finite. Eight samples of
/// one pixel start with coherent camera rays, traced as one packet.
#[allow(clippy::too_many_arguments)]
fn samples(
    integ: &Integrator,
    camera: &Camera,
    pixel: &mut Pixel,
    [x, y, index, s]: [u32; 4],
    n: u32,
    seed: u64,
    opts: &TraceOptions,
    alpha_miss: f32,
) -> (u64, u64) {
    let (mut rays, mut dropped) = (0u64, 0u64);
    let mut add = |mut ps: PathSample| {
        rays += ps.rays as u64;
        if !(ps.radiance.is_finite() && ps.direct.is_finite()) {
            dropped += 1;
            return;
        }
        if let Some(c) = opts.clamp {
            let m = ps.radiance.max_element();
            if m > c {
                let k = c / m;
                ps.radiance *= k;
                ps.direct *= k;
            }
        }
        pixel.add(&ps, alpha_miss);
    };
    if n == 8 {
        let mut samplers: [Sampler; 8] =
            std::array::from_fn(|k| Sampler::new(index, s + k as u32, seed));
        let rays: [(Vec3, Vec3); 8] =
            std::array::from_fn(|k| camera.ray(x, y, samplers[k].next_2d()));
        let first = integ.geo.accel.closest_hit8(&rays, f32::INFINITY);
        integ
            .trace8(&rays, &first, &mut samplers)
            .into_iter()
            .for_each(&mut add);
    } else {
        for k in 0..n {
            let mut sampler = Sampler::new(index, s + k, seed);
            let (o, d) = camera.ray(x, y, sampler.next_2d());
            add(integ.trace(o, d, &mut sampler));
        }
    }
    (rays, dropped)
}

/// Where the next pass ends, given `done` samples a pixel, the first pass's length `first`, the
/// uniform phase's end `base` (`spp` unless distributing), `spp` (0 = no limit) and the samples
/// a pixel that the time left allows (`fit`, with a time budget); and whether it is the
/// shared-out pass. `None` when no time is left.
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
        end = end.min(done + fit);
    }
    Some((end, distributing))
}

/// Sample targets for error-driven allocation: every pixel has `base` samples; the rest of a
/// budget of `spp` a pixel on average goes out in proportion to each pixel's standard
/// deviation (the root of the sum over channels of one sample's variance, since image error
/// is measured per channel), at most `15·base` extra a pixel, in multiples of 8 (one packet).
/// What the capped pixels cannot take is shared among the others (water-filling).
///
/// With `n_i ∝ σ_i` the sum of the pixels' variances `Σ σ_i²/n_i` is smallest for the total
/// (Neyman allocation); on the Cornell box a few hundred pixels on the light's edges hold a
/// third of a uniform render's squared error.
fn plan(pixels: &[Pixel], width: usize, base: u32, spp: u32) -> Vec<u32> {
    let own: Vec<f64> = pixels
        .iter()
        .map(|p| p.sample_variance().iter().sum::<f64>().sqrt())
        .collect();
    // A pixel whose first samples all missed rare bright paths looks converged: its share is
    // at least the mean deviation around it, and a quarter of the image's median.
    let mut sorted = own.clone();
    sorted.sort_by(f64::total_cmp);
    let floor = 0.25 * sorted.get(sorted.len() / 2).copied().unwrap_or(0.0);
    let height = pixels.len() / width.max(1);
    let sigma: Vec<f64> = (0..pixels.len())
        .map(|i| {
            let (x, y) = (i % width, i / width);
            let (mut sum, mut n) = (0.0, 0.0);
            for yy in y.saturating_sub(1)..(y + 2).min(height) {
                for xx in x.saturating_sub(1)..(x + 2).min(width) {
                    sum += own[yy * width + xx];
                    n += 1.0;
                }
            }
            own[i].max(sum / n).max(floor)
        })
        .collect();
    let cap = 15.0 * base as f64;
    let budget = (spp - base) as f64 * pixels.len() as f64;
    let mut capped = vec![false; pixels.len()];
    // Extra samples per unit of deviation among the pixels not capped.
    let mut rate = 0.0;
    for _ in 0..32 {
        let (mut left, mut free_sigma) = (budget, 0.0);
        for (&s, &c) in sigma.iter().zip(&capped) {
            if c {
                left -= cap;
            } else {
                free_sigma += s;
            }
        }
        if free_sigma <= 0.0 || left <= 0.0 {
            break;
        }
        rate = left / free_sigma;
        let mut more = false;
        for (&s, c) in sigma.iter().zip(capped.iter_mut()) {
            if !*c && s * rate > cap {
                *c = true;
                more = true;
            }
        }
        if !more {
            break;
        }
    }
    let uniform = sigma.iter().all(|&s| s == 0.0);
    sigma
        .iter()
        .zip(&capped)
        .map(|(&s, &c)| {
            let extra = if uniform {
                (spp - base) as f64
            } else if c {
                cap
            } else {
                (s * rate).min(cap)
            };
            base + (extra / 8.0).round() as u32 * 8
        })
        .collect()
}

fn mark_converged(pixels: &[Pixel], converged: &mut [bool], threshold: f32) {
    for (p, c) in pixels.iter().zip(converged.iter_mut()) {
        if *c {
            continue;
        }
        let m = p.mean();
        let mean = luminance(glam::Vec3::new(m[0] as f32, m[1] as f32, m[2] as f32)) as f64;
        let se = p.lum_variance_of_mean().sqrt();
        *c = se <= threshold as f64 * mean.max(1e-3);
    }
}

fn progress_bar(spp: u32) -> indicatif::ProgressBar {
    let bar = if spp > 0 {
        indicatif::ProgressBar::new(spp as u64)
    } else {
        indicatif::ProgressBar::new_spinner()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:30}] {pos}/{len} spp  {msg}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar.enable_steady_tick(Duration::from_millis(200));
    bar
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pixel_with_variance(v: f64, n: u32) -> Pixel {
        // n samples alternating m ± √v (sample variance v·n/(n−1)).
        let mut p = Pixel::default();
        let d = v.sqrt();
        for k in 0..n {
            let x = if k % 2 == 0 { 1.0 + d } else { 1.0 - d };
            p.sum = p.sum.map(|s| s + x);
            p.sum_sq = p.sum_sq.map(|s| s + x * x);
            p.count += 1;
        }
        p
    }

    /// Extra samples go in proportion to each pixel's standard deviation, in whole packets,
    /// capped at 16 times the first share (what the cap leaves goes to the others); a pixel
    /// that looks converged among noisy neighbours still gets a share; the total stays near
    /// the budget.
    #[test]
    fn plan_shares_by_standard_deviation_within_the_budget() {
        let (width, base) = (50, 16);
        let mut pixels = vec![pixel_with_variance(0.01, base); 1000];
        pixels[60] = pixel_with_variance(0.04, base); // twice the deviation of the others
        pixels[500] = pixel_with_variance(0.0, base); // looks converged
        pixels[999] = pixel_with_variance(1e6, base); // an outlier in a corner: capped
        let plan = plan(&pixels, width, base, 32);
        assert!(plan.iter().all(|&n| n >= base && (n - base) % 8 == 0));
        assert_eq!(plan[999], 16 * base);
        assert!(plan[60] > plan[200], "{} vs {}", plan[60], plan[200]);
        assert!(plan[500] > base, "{}", plan[500]);
        let total: u64 = plan.iter().map(|&n| n as u64).sum();
        let budget = 32 * 1000;
        assert!(total.abs_diff(budget) <= 8 * 1000, "{total}");
        assert!(
            plan[200] > base,
            "the cap's leftovers are shared: {}",
            plan[200]
        );
    }

    /// Passes end on powers of two up to the first share, then one pass shares out the rest,
    /// or, with a time budget, only what the time left allows.
    #[test]
    fn the_shared_out_pass_keeps_to_the_time_left() {
        assert_eq!(pass_end(0, 1, 32, 64, None), Some((1, false)));
        assert_eq!(pass_end(16, 1, 32, 64, None), Some((32, false)));
        assert_eq!(pass_end(32, 1, 32, 64, None), Some((64, true)));
        assert_eq!(pass_end(32, 1, 32, 64, Some(10)), Some((42, true)));
        assert_eq!(pass_end(32, 1, 32, 64, Some(100)), Some((64, true)));
        assert_eq!(pass_end(32, 1, 32, 64, Some(0)), None);
        // Uniform sampling: base is spp, passes every 64 from 64 on.
        assert_eq!(pass_end(64, 1, 200, 200, None), Some((128, false)));
        assert_eq!(pass_end(192, 1, 200, 200, None), Some((200, false)));
        assert_eq!(pass_end(64, 1, 0, 0, Some(7)), Some((71, false)));
        // Without a time budget the first pass is eight samples, then powers of two again;
        // fewer where the sample count is lower.
        assert_eq!(pass_end(0, 8, 32, 64, None), Some((8, false)));
        assert_eq!(pass_end(8, 8, 32, 64, None), Some((16, false)));
        assert_eq!(pass_end(0, 8, 4, 4, None), Some((4, false)));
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
