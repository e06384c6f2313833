//! Camera paths eight at a time: in SIMD lanes ([`super::lanes`]) where the scene and the CPU
//! allow it, else one after another through the scalar [`Integrator`]. The choice lives here,
//! above both, so that the integrator does not know the lanes written on top of it.

use glam::Vec3;

use super::accel::Hit;
use super::camera::Camera;
use super::geometry::Geometry;
use super::integrator::{Integrator, PathSample};
#[cfg(target_arch = "x86_64")]
use super::lanes::LaneScene;
use super::lights::Lights;
use super::sampler::Sampler;
use crate::scene::Scene;

pub struct Paths<'a> {
    pub integ: Integrator<'a>,
    /// Present where eight paths can run in SIMD lanes.
    #[cfg(target_arch = "x86_64")]
    lanes: Option<LaneScene>,
}

impl<'a> Paths<'a> {
    /// The integrator, and the lanes where `lanes` asks for them and the scene allows them.
    pub fn new(
        scene: &Scene,
        geo: &'a Geometry,
        lights: &'a Lights,
        max_depth: u32,
        keep_ambient: bool,
        lanes: bool,
    ) -> Self {
        #[cfg(not(target_arch = "x86_64"))]
        let _ = lanes;
        Self {
            #[cfg(target_arch = "x86_64")]
            lanes: lanes
                .then(|| LaneScene::new(geo, lights, keep_ambient, scene.light_model.lighting))
                .flatten(),
            integ: Integrator::new(scene, geo, lights, max_depth, keep_ambient),
        }
    }

    /// Whether [`Self::trace_jobs`] runs in SIMD lanes.
    pub fn uses_lanes(&self) -> bool {
        #[cfg(target_arch = "x86_64")]
        return self.lanes.is_some();
        #[cfg(not(target_arch = "x86_64"))]
        false
    }

    /// Traces the camera samples `next` gives, in order, until it gives `None`, and hands
    /// each one's path to `done` in the same order. Camera rays go eight at a time as one
    /// packet; in SIMD lanes a lane whose path ended takes the next sample at once (of the
    /// same pixel or the next), else the paths run one after another. Returns how busy the
    /// lanes were (zero without lanes).
    pub fn trace_jobs(
        &self,
        camera: &Camera,
        seed: u64,
        mut next: impl FnMut() -> Option<Job>,
        mut done: impl FnMut(PathSample),
    ) -> Occupancy {
        #[cfg(target_arch = "x86_64")]
        if let Some(lanes) = &self.lanes {
            // SAFETY: a `LaneScene` exists only where the CPU has AVX2.
            return unsafe {
                super::lanes::stream::trace_jobs(&self.integ, lanes, camera, seed, next, done)
            };
        }
        while let Some(mut group) = Group::next(&self.integ, camera, seed, &mut next) {
            for k in 0..group.len {
                let (o, d) = group.rays[k];
                done(
                    self.integ
                        .trace_from(o, d, group.hits[k], &mut group.samplers[k]),
                );
            }
        }
        Occupancy::default()
    }
}

/// One camera sample to trace: the pixel at `(x, y)`, its linear index and the sample's index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Job {
    pub x: u32,
    pub y: u32,
    pub pixel: u32,
    pub sample: u32,
}

/// How busy the SIMD lanes were: lane slots of all the steps, and those holding a path.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Occupancy {
    pub slots: u64,
    pub busy: u64,
}

/// Up to eight camera samples with their rays, the rays' hits (traced as one packet) and
/// their sample streams after the pixel position.
pub(super) struct Group {
    pub len: usize,
    pub rays: [(Vec3, Vec3); 8],
    pub hits: [Option<Hit>; 8],
    pub samplers: [Sampler; 8],
}

impl Group {
    /// The next (up to) eight samples of `next`; `None` when it has none left.
    pub fn next(
        integ: &Integrator,
        camera: &Camera,
        seed: u64,
        next: &mut impl FnMut() -> Option<Job>,
    ) -> Option<Self> {
        let mut jobs = [None; 8];
        let mut len = 0;
        while len < 8 {
            let Some(job) = next() else { break };
            jobs[len] = Some(job);
            len += 1;
        }
        let first = jobs[0]?;
        let mut samplers: [Sampler; 8] = std::array::from_fn(|k| {
            let j = jobs[k].unwrap_or(first);
            Sampler::new(j.pixel, j.sample, seed)
        });
        // A short group repeats its first ray in the packet's empty lanes.
        let rays: [(Vec3, Vec3); 8] = std::array::from_fn(|k| {
            let j = jobs[k].unwrap_or(first);
            camera.ray(j.x, j.y, samplers[k].next_2d())
        });
        let hits = integ.geo.camera_hits8(&rays, integ.spread);
        Some(Self {
            len,
            rays,
            hits,
            samplers,
        })
    }
}
