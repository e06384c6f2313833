//! The path tracer behind the viewer: one worker thread (its own rayon pool for the tiles)
//! that renders the current scene progressively and restarts whenever the scene changes.
//!
//! Stages, each a complete render ([`trace::render`]) so every image shown carries consistent
//! `variance` and `samples` layers: first a 1-spp preview at a quarter of the resolution, then
//! full resolution at 1, 4, 16, … spp up to the scene's `samples_per_pixel`. When the last
//! previews say a quarter-resolution one would take longer than [`PREVIEW_BUDGET`] (a loaded
//! machine, a large scene), an eighth-resolution one comes first, so that something is on
//! screen within the 100 ms. A new scene cancels the render in flight (its cancel
//! flag; a cancelled stage returns at once, without an image) and starts again from the
//! preview; the window thread never waits for the tracer. The previews run on every core
//! when the window said it has no local image to draw beside them (the global view). The
//! triangles and BVH are built once and kept ([`trace::GeometryCache`]) until an object, mesh
//! or transform changes: the stages, and a camera, light, material or shading change, reuse
//! them.

use std::collections::VecDeque;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, Sender, TryRecvError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crate::image::Rendered;
use crate::scene::Scene;
use crate::trace::{self, GeometryCache, TraceError, TraceOptions};

/// One finished stage.
#[derive(Debug, Clone)]
pub struct GlobalImage {
    /// The [`ViewState::generation`](super::state::ViewState) it shows.
    pub generation: u64,
    pub rendered: Rendered,
    /// Samples per pixel of this stage.
    pub spp: u32,
    /// False for the reduced-resolution previews.
    pub full_resolution: bool,
    /// The resolution divided by this: 1 at full resolution, 4 or 8 for a preview.
    pub reduction: u32,
    /// The threads that traced it.
    pub threads: usize,
    /// Estimated relative standard error of the image mean.
    pub rel_error: f64,
    /// From the restart to this image.
    pub since_restart: Duration,
    /// When the restart that asked for this image happened.
    pub restarted: Instant,
    /// BVHs the tracer has built so far (one per scene whose meshes or transforms changed).
    pub bvh_builds: u64,
}

struct Job {
    scene: Scene,
    generation: u64,
    cancel: Arc<AtomicBool>,
    started: Instant,
    /// Threads for the previews (the full-resolution stages use the tracer's own count).
    preview_threads: usize,
    preview_budget: Duration,
}

/// What a quarter-resolution preview may take before an eighth-resolution one goes first:
/// the window's pick-up and the cancelled stage's return come on top, within 100 ms.
pub const PREVIEW_BUDGET: Duration = Duration::from_millis(50);

/// The worker: send it scenes, poll it for images.
pub struct Tracer {
    jobs: Option<Sender<Job>>,
    results: Receiver<Result<GlobalImage, String>>,
    cancel: Arc<AtomicBool>,
    worker: Option<JoinHandle<()>>,
    threads: usize,
    /// The previews' threads while the window draws nothing beside them.
    idle_window_threads: usize,
    preview_budget: Duration,
}

/// How long the global view holds back the frame that would show a change, waiting for the
/// tracer's preview of it: the 100 ms.
pub const PREVIEW_HOLD: Duration = Duration::from_millis(100);

/// Until when the window holds back a frame for the tracer's preview: in the global view, while
/// no image of the current state has come (`waiting`), within [`PREVIEW_HOLD`] of the restart.
/// Such a frame would show nothing new (the global view of a state without its image is black)
/// and its local draw, composition and present would take the cores from the preview, and
/// then keep the window busy when the preview arrives.
pub fn preview_hold(
    global_view: bool,
    waiting: bool,
    restarted: Option<Instant>,
) -> Option<Instant> {
    let until = restarted? + PREVIEW_HOLD;
    (global_view && waiting && Instant::now() < until).then_some(until)
}

/// `" (1/4 res)"` for a preview at a quarter of the resolution, nothing at full resolution.
pub fn reduction_note(reduction: u32) -> String {
    if reduction > 1 {
        format!(" (1/{reduction} res)")
    } else {
        String::new()
    }
}

/// Samples per pixel of the full-resolution stages for a scene asking for `target`.
pub fn stages(target: u32) -> Vec<u32> {
    let target = target.max(1);
    let mut spp = vec![];
    let mut s = 1;
    while s < target {
        spp.push(s);
        s *= 4;
    }
    spp.push(target);
    spp
}

impl Tracer {
    /// `threads`: the tracer's rayon pool size (`None`: every core but one, at least one, so
    /// the window keeps a core; the previews then take every core while the window is idle).
    /// `wake` is called after each image (or error) is sent, from the worker thread: the
    /// window's event loop wakes to show it.
    pub fn new(threads: Option<usize>, wake: impl Fn() + Send + 'static) -> Self {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let (threads, idle_window_threads) = match threads {
            Some(t) => (t, t),
            None => (cores.saturating_sub(1).max(1), cores),
        };
        let (jobs, job_rx) = mpsc::channel::<Job>();
        let (result_tx, results) = mpsc::channel();
        let worker = std::thread::Builder::new()
            .name("illum-view-tracer".into())
            .spawn(move || work(job_rx, result_tx, threads, &wake))
            .ok();
        Self {
            jobs: Some(jobs),
            results,
            cancel: Arc::new(AtomicBool::new(false)),
            worker,
            threads,
            idle_window_threads,
            preview_budget: PREVIEW_BUDGET,
        }
    }

    /// Stops the render in flight and starts `scene` from the preview. `window_idle`: the
    /// window draws no local image beside the tracer (the global view), so the previews may
    /// take every core.
    pub fn restart(&mut self, scene: &Scene, generation: u64, window_idle: bool) {
        self.cancel.store(true, Ordering::Relaxed);
        self.cancel = Arc::new(AtomicBool::new(false));
        if let Some(jobs) = &self.jobs {
            let _ = jobs.send(Job {
                scene: scene.clone(),
                generation,
                cancel: self.cancel.clone(),
                started: Instant::now(),
                preview_threads: if window_idle {
                    self.idle_window_threads
                } else {
                    self.threads
                },
                preview_budget: self.preview_budget,
            });
        }
    }

    /// The newest finished image, if one arrived since the last call; `Err` when the tracer
    /// refused the scene (the message says why).
    pub fn poll(&self) -> Option<Result<GlobalImage, String>> {
        let mut newest = None;
        while let Ok(r) = self.results.try_recv() {
            newest = Some(r);
        }
        newest
    }
}

impl Drop for Tracer {
    fn drop(&mut self) {
        self.cancel.store(true, Ordering::Relaxed);
        self.jobs = None;
        if let Some(w) = self.worker.take() {
            let _ = w.join();
        }
    }
}

/// How long the previews took lately: whether a quarter-resolution one fits the budget.
#[derive(Debug, Default)]
struct PreviewPace {
    /// What the last few quarter-resolution previews took (BVH build excluded), an
    /// eighth-resolution one counting four times (a quarter of the pixels); newest last.
    quarters: VecDeque<Duration>,
}

/// Previews [`PreviewPace`] remembers: on a machine whose load comes and goes, one fast
/// preview should not drop the eighth-resolution one at once.
const PACE_MEMORY: usize = 4;

impl PreviewPace {
    fn record(&mut self, reduction: u32, took: Duration) {
        if self.quarters.len() == PACE_MEMORY {
            self.quarters.pop_front();
        }
        self.quarters
            .push_back(if reduction == 8 { took * 4 } else { took });
    }

    /// The previews to render, coarsest first: the eighth too when one of the last quarters
    /// did not fit `budget`.
    fn reductions(&self, budget: Duration) -> &'static [u32] {
        if self.quarters.iter().any(|&q| q > budget) {
            &[8, 4]
        } else {
            &[4]
        }
    }
}

/// `scene` with its image `reduction` times smaller on each side (rounded up).
fn reduced(scene: &Scene, reduction: u32) -> Scene {
    let mut scene = scene.clone();
    let s = &mut scene.settings;
    s.width = s.width.div_ceil(reduction).max(1);
    s.height = s.height.div_ceil(reduction).max(1);
    scene
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

fn work(
    jobs: Receiver<Job>,
    results: Sender<Result<GlobalImage, String>>,
    threads: usize,
    wake: &dyn Fn(),
) {
    let mut geometry = GeometryCache::default();
    let mut pace = PreviewPace::default();
    let mut next = jobs.recv().ok();
    while let Some(mut job) = next.take() {
        // Skip to the newest scene.
        while let Ok(newer) = jobs.try_recv() {
            job = newer;
        }
        // From the restart to here: the cancelled stage's return.
        log::debug!(
            "view: tracer: generation {} taken up {:.1} ms after its restart",
            job.generation,
            ms(job.started.elapsed())
        );
        let target = job.scene.settings.samples_per_pixel;
        let mut plan: Vec<(u32, u32)> = pace
            .reductions(job.preview_budget)
            .iter()
            .map(|&r| (r, 1))
            .collect();
        plan.extend(stages(target).into_iter().map(|s| (1, s)));
        for (reduction, spp) in plan {
            match jobs.try_recv() {
                Ok(newer) => {
                    next = Some(newer);
                    break;
                }
                Err(TryRecvError::Disconnected) => return,
                Err(TryRecvError::Empty) => {}
            }
            let preview = reduction > 1;
            let scene = reduced(&job.scene, reduction);
            let stage_threads = if preview {
                job.preview_threads
            } else {
                threads
            };
            let opts = TraceOptions {
                spp,
                time_budget: None,
                target_error: None,
                threads: Some(stage_threads),
                progress: false,
                cancel: Some(job.cancel.clone()),
                layers: true,
                image_if_cancelled: false,
                ..TraceOptions::from_scene(&scene)
            };
            match trace::render_cached(&scene, &opts, &mut geometry) {
                Err(TraceError::Cancelled) => break,
                Ok(out) => {
                    let st = &out.stats;
                    if preview {
                        pace.record(reduction, st.time.saturating_sub(st.build_time));
                    }
                    log::debug!(
                        "view: tracer: generation {} 1/{reduction} res {spp} spp on {stage_threads} \
                         threads, {:.1} ms after its restart: setup {:.1} ms (BVH {:.1}), trace \
                         {:.1} ms, image {:.1} ms",
                        job.generation,
                        ms(job.started.elapsed()),
                        ms(st.setup_time),
                        ms(st.build_time),
                        ms(st.trace_time),
                        ms(st.time.saturating_sub(st.setup_time + st.trace_time)),
                    );
                    let image = GlobalImage {
                        generation: job.generation,
                        rendered: out.rendered,
                        spp,
                        full_resolution: !preview,
                        reduction,
                        threads: stage_threads,
                        rel_error: out.stats.rel_error,
                        since_restart: job.started.elapsed(),
                        restarted: job.started,
                        bvh_builds: geometry.bvh_builds(),
                    };
                    if results.send(Ok(image)).is_err() {
                        return;
                    }
                    wake();
                }
                Err(e) => {
                    if results.send(Err(e.to_string())).is_err() {
                        return;
                    }
                    wake();
                    break;
                }
            }
        }
        if next.is_none() {
            next = jobs.recv().ok();
        }
    }
}

#[cfg(test)]
mod tests;
