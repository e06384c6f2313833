//! glibc's `malloc` set to keep freed heap memory instead of returning it at once.
//!
//! By default glibc hands the top of its heap back to the kernel as soon as more than a
//! (dynamically adjusted) threshold of it is free, and a later allocation faults the same
//! pages in afresh, each cleared by the kernel. lavapipe allocates and frees tens of MiB of
//! vertex and bin storage every frame; in some processes (depending on what else lies at the
//! top of the heap) every frame then paid for ~14,000 page faults: the same 1M-triangle
//! Gouraud frame took 78 ms in one process and 132 ms in the next (`perf stat -e page-faults`:
//! 125k against 521k over 26 frames; docs/performance.md, "Session 16").
//!
//! [`keep_freed_heap`] fixes both thresholds where glibc's adjustment would end up for such a
//! program: blocks of [`MMAP_FROM_BYTES`] or more are mapped (so that huge arrays still grow
//! by `mremap` and go back to the kernel when freed, which the 10M-triangle BVH build relies
//! on), and up to [`KEEP_FREE_BYTES`] of free heap top is kept. The `illum` binary and the
//! benchmarks call it first thing; a program that links the library may do the same.

/// Allocations from this size on are mapped on their own: glibc's largest dynamic
/// threshold on 64-bit systems.
pub const MMAP_FROM_BYTES: usize = 32 << 20;

/// Free memory at the top of the heap kept for the next allocations.
pub const KEEP_FREE_BYTES: usize = 256 << 20;

/// Sets glibc's thresholds (see the module comment); once per process, nothing elsewhere.
pub fn keep_freed_heap() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        static ONCE: std::sync::Once = std::sync::Once::new();
        ONCE.call_once(|| {
            // SAFETY: mallopt only changes allocator parameters; a refusal (return 0) leaves
            // glibc's defaults, which work, only slower.
            unsafe {
                libc::mallopt(libc::M_MMAP_THRESHOLD, MMAP_FROM_BYTES as libc::c_int);
                libc::mallopt(libc::M_TRIM_THRESHOLD, KEEP_FREE_BYTES as libc::c_int);
            }
        });
    }
}
