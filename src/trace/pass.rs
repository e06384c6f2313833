//! One pass of a render over a run of pixels: each pixel's samples `[done, end)` (or its
//! planned share) streamed through the paths in index order, pixel after pixel, and folded
//! into its canonical pieces ([`super::sums`]). The render's tiles and a shard's rows both go
//! through [`Pass::pixels`], so every sample is traced the same way in either.

use super::TraceOptions;
use super::camera::Camera;
use super::film::Tile;
use super::integrator::PathSample;
use super::paths::{Job, Paths};
use super::render::is_set;
use super::sums::{Pieces, Sums};

/// One pass: samples `done..end` (or a pixel's planned target) of every pixel not converged.
pub(super) struct Pass<'a> {
    pub tracer: &'a Paths<'a>,
    pub camera: &'a Camera,
    pub opts: &'a TraceOptions,
    pub width: usize,
    pub done: u32,
    pub end: u32,
    pub planned: Option<&'a [u32]>,
}

impl Pass<'_> {
    /// Traces the pass into `tile`; returns rays, paths and dropped samples. Stops between
    /// packets once cancelled, so a pixel keeps a contiguous prefix of its samples.
    pub fn tile(&self, tile: &mut Tile, converged: Option<&[bool]>) -> (u64, u64, u64) {
        let (acc, _) = self.pixels(tile.first, tile.pixels.len(), converged, |k, pieces| {
            for (_, sums) in pieces.pieces() {
                tile.add_sums(k, sums);
            }
        });
        acc
    }

    /// How many samples the pass gives pixel `k` of a run of pixels from linear index `first`.
    fn samples_of(&self, first: usize, k: usize, converged: Option<&[bool]>) -> u32 {
        if converged.is_some_and(|c| c[k]) {
            return 0;
        }
        let end = self.planned.map_or(self.end, |t| t[first + k]);
        end.saturating_sub(self.done)
    }

    /// Traces the pass over the `count` pixels from linear index `first` (all but the
    /// `converged` ones), each pixel's samples in index order, and calls `fold(k, pieces)`
    /// with the canonical pieces of pixel `k` of the run once it has them all (or, cancelled,
    /// as many as it finished: a contiguous prefix). Returns rays, paths and dropped samples,
    /// and whether the pass was cancelled before the run's end.
    pub fn pixels(
        &self,
        first: usize,
        count: usize,
        converged: Option<&[bool]>,
        mut fold: impl FnMut(usize, &Pieces),
    ) -> ((u64, u64, u64), bool) {
        let cancel = self.opts.cancel.as_deref();
        let mut cancelled = false;
        // The pixel whose samples are being started, and its next sample.
        let (mut k, mut s, mut end) = (0usize, self.done, self.done);
        let mut started = false;
        let next = || {
            while s == end {
                if started {
                    k += 1;
                }
                started = true;
                if k >= count {
                    return None;
                }
                s = self.done;
                end = self.done + self.samples_of(first, k, converged);
            }
            // A pixel's samples start in index order, so stopping here keeps a prefix.
            if (s - self.done).is_multiple_of(8) && is_set(cancel) {
                cancelled = true;
                return None;
            }
            let index = first + k;
            let job = Job {
                x: (index % self.width) as u32,
                y: (index / self.width) as u32,
                pixel: index as u32,
                sample: s,
            };
            s += 1;
            Some(job)
        };
        // The pixel whose paths come back next, and how many it still waits for.
        let mut acc = (0u64, 0u64, 0u64);
        let mut pieces = Pieces::new(self.done);
        if count == 0 {
            return (acc, false);
        }
        let (mut back, mut left) = (0usize, self.samples_of(first, 0, converged));
        let done = |ps: PathSample| {
            while left == 0 {
                back += 1;
                left = self.samples_of(first, back, converged);
            }
            acc.0 += ps.rays as u64;
            acc.1 += 1;
            pieces.push(self.leaf(ps, &mut acc.2));
            left -= 1;
            if left == 0 {
                fold(back, &pieces);
                pieces.restart(self.done);
            }
        };
        let seed = self.opts.seed;
        self.tracer.trace_jobs(self.camera, seed, next, done);
        if cancelled && left > 0 && back < count {
            // The samples this pixel finished before the pass stopped.
            fold(back, &pieces);
        }
        (acc, cancelled)
    }

    /// A path's sample as a leaf of the pixel's sums: clamped if asked, and a zero leaf
    /// (counted in `dropped`) if not finite, so the summation tree depends on indices only.
    fn leaf(&self, mut ps: PathSample, dropped: &mut u64) -> Sums {
        if !(ps.radiance.is_finite() && ps.direct.is_finite()) {
            *dropped += 1;
            return Sums::default();
        }
        if let Some(c) = self.opts.clamp {
            let m = ps.radiance.max_element();
            if m > c {
                let f = c / m;
                ps.radiance *= f;
                ps.direct *= f;
            }
        }
        Sums::leaf(&ps)
    }
}
