//! The path tracer behind the viewer: one worker thread (its own rayon pool for the tiles)
//! that renders the current scene progressively and restarts whenever the scene changes.
//!
//! Stages, each a complete render ([`trace::render`]) so every image shown carries consistent
//! `variance` and `samples` layers: first a quarter-resolution 1-spp preview (on screen within
//! a few tens of milliseconds on the default scene), then full resolution at 1, 4, 16, … spp up
//! to the scene's `samples_per_pixel`. A new scene cancels the render in flight (its cancel
//! flag; a cancelled stage returns at once, without an image) and starts again from the
//! preview; the window thread never waits for the tracer. The triangles and BVH are built once
//! and kept ([`trace::GeometryCache`]) until an object, mesh or transform changes: the stages,
//! and a camera, light, material or shading change, reuse them.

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
    /// False for the reduced-resolution preview.
    pub full_resolution: bool,
    /// Estimated relative standard error of the image mean.
    pub rel_error: f64,
    /// From the restart to this image.
    pub since_restart: Duration,
    /// BVHs the tracer has built so far (one per scene whose meshes or transforms changed).
    pub bvh_builds: u64,
}

struct Job {
    scene: Scene,
    generation: u64,
    cancel: Arc<AtomicBool>,
    started: Instant,
}

/// The worker: send it scenes, poll it for images.
pub struct Tracer {
    jobs: Option<Sender<Job>>,
    results: Receiver<Result<GlobalImage, String>>,
    cancel: Arc<AtomicBool>,
    worker: Option<JoinHandle<()>>,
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
    /// the window keeps a core). `wake` is called after each image (or error) is sent, from
    /// the worker thread: the window's event loop wakes to show it.
    pub fn new(threads: Option<usize>, wake: impl Fn() + Send + 'static) -> Self {
        let threads = threads.unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map(|n| n.get().saturating_sub(1).max(1))
                .unwrap_or(1)
        });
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
        }
    }

    /// Stops the render in flight and starts `scene` from the preview.
    pub fn restart(&mut self, scene: &Scene, generation: u64) {
        self.cancel.store(true, Ordering::Relaxed);
        self.cancel = Arc::new(AtomicBool::new(false));
        if let Some(jobs) = &self.jobs {
            let _ = jobs.send(Job {
                scene: scene.clone(),
                generation,
                cancel: self.cancel.clone(),
                started: Instant::now(),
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

fn work(
    jobs: Receiver<Job>,
    results: Sender<Result<GlobalImage, String>>,
    threads: usize,
    wake: &dyn Fn(),
) {
    let mut geometry = GeometryCache::default();
    let mut next = jobs.recv().ok();
    while let Some(mut job) = next.take() {
        // Skip to the newest scene.
        while let Ok(newer) = jobs.try_recv() {
            job = newer;
        }
        let target = job.scene.settings.samples_per_pixel;
        let mut plan = vec![(true, 1)];
        plan.extend(stages(target).into_iter().map(|s| (false, s)));
        for (preview, spp) in plan {
            match jobs.try_recv() {
                Ok(newer) => {
                    next = Some(newer);
                    break;
                }
                Err(TryRecvError::Disconnected) => return,
                Err(TryRecvError::Empty) => {}
            }
            let mut scene = job.scene.clone();
            if preview {
                let s = &mut scene.settings;
                s.width = s.width.div_ceil(4).max(1);
                s.height = s.height.div_ceil(4).max(1);
            }
            let opts = TraceOptions {
                spp,
                time_budget: None,
                target_error: None,
                threads: Some(threads),
                progress: false,
                cancel: Some(job.cancel.clone()),
                layers: true,
                image_if_cancelled: false,
                ..TraceOptions::from_scene(&scene)
            };
            match trace::render_cached(&scene, &opts, &mut geometry) {
                Err(TraceError::Cancelled) => break,
                Ok(out) => {
                    let image = GlobalImage {
                        generation: job.generation,
                        rendered: out.rendered,
                        spp,
                        full_resolution: !preview,
                        rel_error: out.stats.rel_error,
                        since_restart: job.started.elapsed(),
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
mod tests {
    use super::*;

    #[test]
    fn stages_grow_by_four_and_end_at_the_target() {
        assert_eq!(stages(64), vec![1, 4, 16, 64]);
        assert_eq!(stages(100), vec![1, 4, 16, 64, 100]);
        assert_eq!(stages(1), vec![1]);
        assert_eq!(stages(0), vec![1]);
    }

    #[test]
    fn a_restart_cancels_and_the_newest_scene_is_traced() {
        let mut scene = crate::scene::default_scene();
        scene.settings.width = 16;
        scene.settings.height = 16;
        scene.settings.samples_per_pixel = 4;
        let wakes = Arc::new(std::sync::atomic::AtomicUsize::new(0));
        let counter = wakes.clone();
        let mut tracer = Tracer::new(Some(1), move || {
            counter.fetch_add(1, Ordering::Relaxed);
        });
        tracer.restart(&scene, 1);
        tracer.restart(&scene, 2);
        let deadline = Instant::now() + Duration::from_secs(60);
        let (mut last, mut arrivals) = (None, 0);
        while Instant::now() < deadline {
            if let Some(r) = tracer.poll() {
                arrivals += 1;
                let image = r.expect("the default scene traces");
                let done = image.full_resolution && image.spp == 4;
                last = Some(image);
                if done && last.as_ref().unwrap().generation == 2 {
                    break;
                }
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        let last = last.expect("an image arrived");
        assert_eq!(
            (last.generation, last.spp, last.full_resolution),
            (2, 4, true)
        );
        assert_eq!(last.rendered.color.width, 16);
        // Every image sent woke the window (a poll sees one or more of them).
        assert!(
            wakes.load(Ordering::Relaxed) >= arrivals,
            "{arrivals} arrivals"
        );
    }

    /// Waits for the full-resolution image of `generation` at `spp`.
    fn image_of(tracer: &Tracer, generation: u64, spp: u32) -> GlobalImage {
        let deadline = Instant::now() + Duration::from_secs(60);
        while Instant::now() < deadline {
            if let Some(r) = tracer.poll() {
                let image = r.expect("the scene traces");
                if image.generation == generation && image.full_resolution && image.spp == spp {
                    return image;
                }
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        panic!("no {spp} spp image of generation {generation}");
    }

    /// The stages and a camera, light or material change trace over the BVH built for the
    /// first scene; a moved object builds a new one.
    #[test]
    fn the_bvh_is_built_once_until_an_object_moves() {
        let mut scene = crate::scene::default_scene();
        scene.settings.width = 16;
        scene.settings.height = 16;
        scene.settings.samples_per_pixel = 4;
        let mut tracer = Tracer::new(Some(1), || {});
        tracer.restart(&scene, 1);
        // The preview and two full-resolution stages, one build.
        assert_eq!(image_of(&tracer, 1, 4).bvh_builds, 1);
        let mut edited = scene.clone();
        edited.camera = crate::view::camera::orbit(&scene.camera, 30.0, 10.0);
        edited.objects[0].material.front.shininess = 200.0;
        edited.lights[0].diffuse *= 0.5;
        tracer.restart(&edited, 2);
        assert_eq!(image_of(&tracer, 2, 4).bvh_builds, 1);
        edited.objects[0].transform *= glam::Mat4::from_translation(glam::Vec3::Y);
        tracer.restart(&edited, 3);
        assert_eq!(image_of(&tracer, 3, 4).bvh_builds, 2);
    }
}
