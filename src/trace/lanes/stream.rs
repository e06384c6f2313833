//! Camera samples streamed through the eight lanes: a lane whose path ended takes the next
//! sample at once (of the same pixel or of the next one) instead of idling until all eight
//! paths have ended, which left a third of the lane slots empty on the Cornell box. Camera
//! rays are still traced eight at a time as packets, ahead of the lanes that take them, and the
//! paths are handed back in the order the samples were asked for.
//!
//! Each lane computes only from its own sample, so a sample's path is the same bits whichever
//! lane traces it and whatever the others hold (tested against [`super::trace8`]).

use super::{Flight, LaneScene};
use crate::trace::camera::Camera;
use crate::trace::integrator::{Integrator, PathSample};
use crate::trace::paths::{Group, Job, Occupancy};

/// Paths finished but not yet handed back, at most: a lane that is far behind (a long path)
/// holds back the ones after it; beyond this many the free lanes wait for it.
const WINDOW: usize = 512;

/// [`crate::trace::paths::Paths::trace_jobs`] in lanes.
#[target_feature(enable = "avx2")]
pub fn trace_jobs(
    integ: &Integrator,
    lanes: &LaneScene,
    camera: &Camera,
    seed: u64,
    mut next: impl FnMut() -> Option<Job>,
    mut done: impl FnMut(PathSample),
) -> Occupancy {
    let mut flight = Flight::new();
    let mut finished: Vec<Option<PathSample>> = vec![None; WINDOW];
    // Sequence numbers: of each lane's sample, of the next sample to start, and of the next
    // one to hand back.
    let mut lane_job = [0usize; 8];
    let (mut started, mut handed) = (0usize, 0usize);
    let mut group: Option<Group> = None;
    let mut taken = 0;
    let mut occupancy = Occupancy::default();
    let mut more = true;
    loop {
        // Fill the free lanes.
        let mut free = !flight.busy() & 0xff;
        while more && free != 0 && started - handed < WINDOW {
            if group.as_ref().is_none_or(|g| taken == g.len) {
                group = Group::next(integ, camera, seed, &mut next);
                taken = 0;
                if group.is_none() {
                    more = false;
                    break;
                }
            }
            let g = group.as_ref().expect("a group with samples left");
            let k = free.trailing_zeros() as usize;
            free &= free - 1;
            flight.start(k, g.rays[taken], g.hits[taken], &g.samplers[taken]);
            taken += 1;
            lane_job[k] = started;
            started += 1;
        }
        let busy = flight.busy();
        if busy == 0 {
            break;
        }
        occupancy.slots += 8;
        occupancy.busy += busy.count_ones() as u64;
        let ended = flight.step(integ, lanes);
        flight.finish(ended, |k, s| finished[lane_job[k] % WINDOW] = Some(s));
        while let Some(s) = finished[handed % WINDOW].take() {
            done(s);
            handed += 1;
        }
    }
    debug_assert_eq!(started, handed, "every sample started is handed back");
    occupancy
}
