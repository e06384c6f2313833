//! Keeps contexts with the validation layer on from overlapping across threads.
//!
//! The Khronos validation layer (1.3.239, Debian 12's) files each instance's and device's data
//! in one process-wide map that every call through the layer reads and that creating or
//! destroying an instance or device writes, with no lock (`GetLayerDataPtr`, whose source
//! says "We probably should lock here"). Parallel tests that make, use and drop contexts on
//! several threads crashed in the layer: once in `vkGetDeviceProcAddr` while another thread
//! was in `vkCreateInstance`, once in `vkUpdateDescriptorSets` while another created a device.
//! So a context with the layer on holds a claim for its whole life, and a context with the
//! layer on made by another thread waits until no such claim is held. One thread may hold
//! several (calls from one thread never overlap). Without the layer nothing waits: the map
//! is the layer's, and Vulkan itself allows these calls from any thread.

use std::sync::{Condvar, Mutex, MutexGuard};
use std::thread::ThreadId;

struct Holder {
    thread: ThreadId,
    claims: usize,
}

static HOLDER: Mutex<Option<Holder>> = Mutex::new(None);
static RELEASED: Condvar = Condvar::new();

fn holder() -> MutexGuard<'static, Option<Holder>> {
    // The guarded value is a thread id and a count, never left half-updated by a panic.
    HOLDER.lock().unwrap_or_else(|p| p.into_inner())
}

/// The calling thread's claim on the validation layer; released when dropped (from any
/// thread).
pub(super) struct LayerClaim(());

/// Waits until no other thread holds a claim, then takes one.
pub(super) fn claim_layer() -> LayerClaim {
    let me = std::thread::current().id();
    let mut held = holder();
    loop {
        match held.as_mut() {
            None => {
                *held = Some(Holder {
                    thread: me,
                    claims: 1,
                });
                break;
            }
            Some(h) if h.thread == me => {
                h.claims += 1;
                break;
            }
            Some(_) => held = RELEASED.wait(held).unwrap_or_else(|p| p.into_inner()),
        }
    }
    LayerClaim(())
}

impl Drop for LayerClaim {
    fn drop(&mut self) {
        let mut held = holder();
        if let Some(h) = held.as_mut() {
            h.claims -= 1;
            if h.claims == 0 {
                *held = None;
                RELEASED.notify_all();
            }
        }
    }
}
