//! Large read-mostly arrays (the BVH nodes and triangle blocks of big scenes) in memory that
//! Linux backs with 2 MiB pages: an incoherent ray touches a few dozen scattered cache lines of
//! a tree of tens of MiB, and with 4 KiB pages nearly each of them also misses the TLB. On the
//! 1M-triangle sphere's incoherent rays (2 threads) this gave 7 to 25 % more rays per second
//! in eight alternating pairs, with no change to the build time (docs/performance.md).

/// Below this many bytes, 4 KiB pages cost little.
const ABOVE_BYTES: usize = 8 << 20;

/// Advises transparent huge pages for `v`'s allocation, to take effect as its pages are first
/// touched: call it before filling `v`. Harmless (advice only) where it does not apply.
pub fn advise<T>(v: &Vec<T>) {
    let bytes = v.capacity() * size_of::<T>();
    if bytes < ABOVE_BYTES {
        return;
    }
    crate::huge_pages::advise_range(v.as_ptr().cast(), bytes);
}

#[cfg(all(test, target_os = "linux"))]
mod tests {
    use super::*;
    use crate::huge_pages::vm_flags;

    const HUGE: usize = 2 << 20;

    #[test]
    fn large_arrays_are_advised_for_huge_pages_and_keep_their_contents() {
        if !std::path::Path::new("/sys/kernel/mm/transparent_hugepage").exists() {
            eprintln!("skipped: this kernel has no transparent huge pages");
            return;
        }
        let mut big: Vec<u64> = Vec::with_capacity(ABOVE_BYTES / 8 * 2);
        advise(&big);
        big.extend(0..big.capacity() as u64);
        let aligned = (big.as_ptr() as usize).next_multiple_of(HUGE);
        let flags = vm_flags(aligned).expect("the mapping in /proc/self/smaps");
        assert!(flags.split(' ').any(|f| f == "hg"), "VmFlags: {flags}");
        assert!(big.iter().enumerate().all(|(i, &x)| x == i as u64));
    }
}
