//! Transparent huge pages (2 MiB) for large allocations on Linux.
//!
//! A fresh allocation of many MiB is paid for page by page as it is first written: a fault,
//! a cleared 4 KiB page and its bookkeeping each time. Building the BVH of a 1M-triangle mesh
//! fills a few hundred MiB of fresh arrays (obvhs's and illum's), and with 4 KiB pages about a
//! quarter of the build was the kernel's fault path. Advised for huge pages, each 2 MiB takes
//! one fault: the build of `cargo bench --bench trace -- build_1m` fell from 387–487 to
//! 235–257 ms (docs/performance.md, "Session 14").
//!
//! [`HugePageAlloc`] is the system allocator with that advice for every allocation of 4 MiB
//! or more; the `illum` binary and the benchmarks use it. A program that links the library
//! can do the same:
//!
//! ```
//! #[global_allocator]
//! static ALLOC: illum::huge_pages::HugePageAlloc = illum::huge_pages::HugePageAlloc;
//! # fn main() {}
//! ```

use std::alloc::{GlobalAlloc, Layout, System};

const HUGE: usize = 2 << 20;

/// Allocations from this size on are advised (each holds at least one whole 2 MiB page).
pub const ADVISED_FROM_BYTES: usize = 4 << 20;

/// Advises transparent huge pages for the whole 2 MiB pages inside `bytes` bytes at `start`,
/// to take effect as they are first touched. Advice only: contents are unchanged, and it does
/// nothing where it does not apply (other systems, THP off, `never` in
/// `/sys/kernel/mm/transparent_hugepage/enabled`).
pub(crate) fn advise_range(start: *const u8, bytes: usize) {
    #[cfg(target_os = "linux")]
    {
        let start = start as usize;
        let first = start.next_multiple_of(HUGE);
        let end = start.saturating_add(bytes) & !(HUGE - 1);
        if end > first {
            // SAFETY: the range lies within the caller's allocation; advice changes no
            // contents, and an error (an old kernel) leaves the pages as they were.
            unsafe {
                libc::madvise(first as *mut libc::c_void, end - first, libc::MADV_HUGEPAGE);
            }
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = (start, bytes);
}

/// The system allocator, with huge pages advised for allocations of [`ADVISED_FROM_BYTES`] or
/// more (see the module comment).
#[derive(Debug, Clone, Copy, Default)]
pub struct HugePageAlloc;

// SAFETY: every call is System's own; the advice after it changes no memory contents.
unsafe impl GlobalAlloc for HugePageAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's promises are System's.
        let p = unsafe { System.alloc(layout) };
        advise_large(p, layout.size());
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as for `alloc`.
        let p = unsafe { System.alloc_zeroed(layout) };
        advise_large(p, layout.size());
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as for `alloc`.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: as for `alloc`.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        // Pages already touched stay as they are; the grown part is faulted in huge.
        if new_size > layout.size() {
            advise_large(p, new_size);
        }
        p
    }
}

fn advise_large(p: *mut u8, size: usize) {
    if size >= ADVISED_FROM_BYTES && !p.is_null() {
        advise_range(p, size);
    }
}

#[cfg(all(test, target_os = "linux"))]
/// The `VmFlags` of the mapping of this process that holds `address`.
pub(crate) fn vm_flags(address: usize) -> Option<String> {
    let smaps = std::fs::read_to_string("/proc/self/smaps").ok()?;
    let mut inside = false;
    for line in smaps.lines() {
        let range = line
            .split_whitespace()
            .next()
            .and_then(|r| r.split_once('-'));
        if let Some((lo, hi)) = range
            && let (Ok(lo), Ok(hi)) = (usize::from_str_radix(lo, 16), usize::from_str_radix(hi, 16))
        {
            inside = (lo..hi).contains(&address);
        } else if inside && let Some(flags) = line.strip_prefix("VmFlags:") {
            return Some(flags.trim().to_string());
        }
    }
    None
}

#[cfg(all(test, target_os = "linux"))]
mod tests {
    use super::*;

    pub(crate) fn thp_available() -> bool {
        std::fs::read_to_string("/sys/kernel/mm/transparent_hugepage/enabled")
            .is_ok_and(|mode| !mode.contains("[never]"))
    }

    /// Large allocations, plain, zeroed and grown, come back advised (`hg` in their mapping's
    /// flags) with their contents intact.
    #[test]
    fn large_allocations_are_advised_and_keep_their_contents() {
        if !thp_available() {
            eprintln!("skipped: this kernel has no transparent huge pages");
            return;
        }
        let a = HugePageAlloc;
        let big = Layout::from_size_align(3 * HUGE, 8).unwrap();
        let advised = |p: *mut u8, size: usize| {
            let inside = (p as usize).next_multiple_of(HUGE);
            assert!(inside + HUGE <= p as usize + size);
            let flags = vm_flags(inside).expect("the mapping in /proc/self/smaps");
            flags.split(' ').any(|f| f == "hg")
        };
        // SAFETY: layouts are non-zero; every pointer is freed with its own layout.
        unsafe {
            let p = a.alloc(big);
            assert!(!p.is_null());
            p.write_bytes(7, big.size());
            assert!(advised(p, big.size()));
            let z = a.alloc_zeroed(big);
            assert!(
                std::slice::from_raw_parts(z, big.size())
                    .iter()
                    .all(|&b| b == 0)
            );
            assert!(advised(z, big.size()));
            a.dealloc(z, big);

            let small = Layout::from_size_align(64 << 10, 8).unwrap();
            let s = a.alloc(small);
            s.write_bytes(1, small.size());
            let grown = a.realloc(s, small, 4 * HUGE);
            assert!(
                std::slice::from_raw_parts(grown, small.size())
                    .iter()
                    .all(|&b| b == 1)
            );
            assert!(advised(grown, 4 * HUGE));
            a.dealloc(grown, Layout::from_size_align(4 * HUGE, 8).unwrap());

            assert!(
                std::slice::from_raw_parts(p, big.size())
                    .iter()
                    .all(|&b| b == 7)
            );
            a.dealloc(p, big);
        }
    }
}
