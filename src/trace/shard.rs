//! One shard of a render: samples `[A, B)` of the rows `[r0, r1)`, each pixel's canonical
//! pieces of `[A, B)` kept apart (see [`super::sums`]) so that a merge can rebuild the
//! canonical sum of `[0, N)` exactly; and the film conversion a merge ends with.
//!
//! A and B are multiples of 8 (or B = N): samples are traced in packets of eight aligned on
//! multiples of 8, as the one-machine render's passes trace them, so every sample is traced
//! the same way (SIMD lanes round differently from one path at a time).

use std::time::{Duration, Instant};

use glam::DMat4;
use rayon::prelude::*;

use super::camera::Camera;
use super::film::{Film, FilmLayers};
use super::geometry::Geometry;
use super::lights::Lights;
use super::pass::Pass;
use super::paths::Paths;
use super::render::{TILE_ROWS, worker_threads};
use super::sums::{Span, Sums, canonical_spans};
use super::{TraceError, TraceOptions};
use crate::image::Rendered;
use crate::scene::Scene;

/// Which part of a render a shard does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShardSpec {
    /// Sample indices `[A, B)` of every pixel, within `[0, opts.spp)`.
    pub samples: Span,
    /// Image rows `[r0, r1)`.
    pub rows: (u32, u32),
}

/// What a shard produced.
pub struct ShardOutput {
    /// The canonical pieces of the sample range, the same for every pixel.
    pub spans: Vec<Span>,
    /// `spans.len()` sums per pixel of the rows, pixel after pixel.
    pub sums: Vec<Sums>,
    /// Whether eight paths ran in SIMD lanes (their rounding differs from one at a time).
    pub lanes: bool,
    /// Process-side time: scene and BVH ready, and the whole shard.
    pub setup_time: Duration,
    pub time: Duration,
    pub rays: u64,
}

fn invalid(option: &'static str, message: String) -> TraceError {
    TraceError::Invalid { option, message }
}

/// Checks that `spec` is a shard of this render that can merge exactly.
fn validate(scene: &Scene, opts: &TraceOptions, spec: &ShardSpec) -> Result<(), TraceError> {
    let (a, b) = spec.samples;
    let n = opts.spp;
    if opts.time_budget.is_some()
        || opts.target_error.is_some()
        || opts.adaptive.is_some()
        || opts.distribute
    {
        return Err(invalid(
            "samples",
            "a shard renders a fixed sample range: no time budget, target error, adaptive \
             sampling or error-driven allocation"
                .into(),
        ));
    }
    if a >= b || b > n {
        return Err(invalid(
            "samples",
            format!("{a}..{b} is not a non-empty range within 0..{n} (the spp)"),
        ));
    }
    if a % 8 != 0 || (b % 8 != 0 && b != n) {
        return Err(invalid(
            "samples",
            format!(
                "{a}..{b}: both ends must be multiples of 8 (the end may be the spp, {n}): \
                 samples are traced in aligned packets of eight"
            ),
        ));
    }
    let h = scene.settings.height;
    let (r0, r1) = spec.rows;
    if r0 >= r1 || r1 > h || opts.max_depth == 0 || scene.settings.width == 0 {
        return Err(invalid(
            "tile",
            format!("rows {r0}..{r1} are not a non-empty part of the {h} rows"),
        ));
    }
    Ok(())
}

/// Renders one shard. The film memory check of [`super::render`] does not apply: a shard
/// keeps `spans × 120` bytes a pixel of its rows.
pub fn render_shard(
    scene: &Scene,
    opts: &TraceOptions,
    spec: &ShardSpec,
) -> Result<ShardOutput, TraceError> {
    validate(scene, opts, spec)?;
    let start = Instant::now();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(worker_threads(opts.threads).unwrap_or(0))
        .build()?;
    pool.install(|| {
        let geo = Geometry::new(scene)?;
        let lights = Lights::new(scene, &geo);
        let tracer = Paths::new(
            scene,
            &geo,
            &lights,
            opts.max_depth,
            opts.keep_ambient,
            opts.lanes,
        );
        let camera = Camera::new(scene);
        let setup_time = start.elapsed();
        let (a, b) = spec.samples;
        let w = scene.settings.width as usize;
        let spans = canonical_spans(a, b);
        let p = spans.len();
        let first = spec.rows.0 as usize * w;
        let pixels = (spec.rows.1 - spec.rows.0) as usize * w;
        let mut sums = Vec::new();
        sums.try_reserve_exact(pixels * p)
            .map_err(|_| TraceError::Memory {
                message: format!("a shard of {pixels} pixels x {p} pieces could not be held"),
            })?;
        sums.resize(pixels * p, Sums::default());
        // A shard is never cancelled half-way: its pieces must be whole.
        let opts = TraceOptions {
            cancel: None,
            ..opts.clone()
        };
        let pass = Pass {
            tracer: &tracer,
            camera: &camera,
            opts: &opts,
            width: w,
            done: a,
            end: b,
            planned: None,
        };
        let rays: u64 = sums
            .par_chunks_mut(p * w * TILE_ROWS)
            .enumerate()
            .map(|(t, chunk)| {
                let start = first + t * w * TILE_ROWS;
                let (acc, _) = pass.pixels(start, chunk.len() / p, None, |k, pieces| {
                    let out = &mut chunk[k * p..(k + 1) * p];
                    for (o, (_, s)) in out.iter_mut().zip(pieces.pieces()) {
                        *o = *s;
                    }
                });
                acc.0
            })
            .sum();
        Ok(ShardOutput {
            spans,
            sums,
            lanes: tracer.uses_lanes(),
            setup_time,
            time: start.elapsed(),
            rays,
        })
    })
}

/// The image a render whose film ended with `sums` (one per pixel, row-major) gives:
/// exactly [`super::render`]'s conversion, with the AOV layers when `layers` (as a render
/// with [`TraceOptions::layers`] keeps them). `alpha_miss` is the background's alpha and
/// `view` the camera's world → eye matrix.
pub fn rendered_from_sums(
    width: u32,
    height: u32,
    layers: bool,
    alpha_miss: f32,
    view: DMat4,
    sums: &[Sums],
) -> Result<Rendered, TraceError> {
    let keep = FilmLayers {
        sum_sq: layers,
        aovs: layers,
    };
    let mut film = Film::new(width, height, keep).ok_or_else(|| TraceError::Memory {
        message: format!("the {width}x{height} film could not be allocated"),
    })?;
    let n = film.pixels.len();
    if sums.len() != n {
        return Err(invalid(
            "sums",
            format!("{} sums for {width}x{height} pixels", sums.len()),
        ));
    }
    let mut tiles = film.tiles(n.max(1));
    if let Some(tile) = tiles.first_mut() {
        for (k, s) in sums.iter().enumerate() {
            tile.add_sums(k, s);
        }
    }
    drop(tiles);
    Ok(film.into_rendered(alpha_miss, view))
}
