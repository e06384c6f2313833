//! A pixel's camera paths eight at a time: in SIMD lanes ([`super::lanes`]) where the scene and
//! the CPU allow it, else one after another through the scalar [`Integrator`]. The choice lives
//! here, above both, so that the integrator does not know the lanes written on top of it.

use glam::Vec3;

use super::accel::Hit;
use super::geometry::Geometry;
use super::integrator::{Integrator, PathSample};
#[cfg(target_arch = "x86_64")]
use super::lanes::{LaneScene, Sampler8};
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

    /// Whether [`Self::trace8`] runs in SIMD lanes.
    pub fn uses_lanes(&self) -> bool {
        #[cfg(target_arch = "x86_64")]
        return self.lanes.is_some();
        #[cfg(not(target_arch = "x86_64"))]
        false
    }

    /// Eight camera paths of one pixel whose first hits are known (traced in a packet): in
    /// SIMD lanes where the scene allows it, else one after another.
    pub fn trace8(
        &self,
        rays: &[(Vec3, Vec3); 8],
        first: &[Option<Hit>; 8],
        samplers: &mut [Sampler; 8],
    ) -> [PathSample; 8] {
        let integ = &self.integ;
        #[cfg(target_arch = "x86_64")]
        if let Some(lanes) = &self.lanes {
            // SAFETY: a `LaneScene` exists only where the CPU has AVX2.
            unsafe {
                if let Some(mut lane_sampler) = Sampler8::from_lanes(samplers) {
                    return super::lanes::trace8(integ, lanes, rays, first, &mut lane_sampler);
                }
            }
        }
        std::array::from_fn(|k| integ.trace_from(rays[k].0, rays[k].1, first[k], &mut samplers[k]))
    }
}
