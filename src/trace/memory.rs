//! Before rendering: the memory a render needs (film, output image, scene and BVH) against what
//! this process can have, so that a render too large fails at once with the sizes named instead
//! of being killed (or aborting in the allocator) minutes in.
//!
//! What the process can have is the least of `MemAvailable` in `/proc/meminfo`, the address
//! space left under `RLIMIT_AS` (the limit less `VmSize`) and the cgroup's `memory.max` less its
//! `memory.current`; each is skipped where the system does not say.

use super::TraceError;
use super::film::FilmLayers;

/// Scene triangles, the BVH over them and its build's working memory, per triangle: 96 bytes of
/// triangle data, about 64 of nodes and blocks (measured: 62.6 on the 1M-triangle sphere, 63.4
/// on a 40k one; 74.7 and 73.6 before leaves shared blocks), and a generous bound for obvhs's
/// build arrays, which are freed when the build ends.
pub const SCENE_BYTES_PER_TRIANGLE: u64 = 400;

/// The memory a render needs, by part.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MemoryNeed {
    pub film: u64,
    pub output: u64,
    pub scene: u64,
}

impl MemoryNeed {
    /// For a `width`×`height` render keeping `layers`, with `extra_per_pixel` bytes of
    /// bookkeeping (adaptive flags, allocation plan), over `triangles` triangles.
    pub fn of(
        width: u32,
        height: u32,
        layers: FilmLayers,
        extra_per_pixel: usize,
        triangles: usize,
    ) -> Self {
        let pixels = width as u64 * height as u64;
        Self {
            film: pixels * (layers.film_bytes() + extra_per_pixel) as u64,
            output: pixels * layers.output_bytes() as u64,
            scene: triangles as u64 * SCENE_BYTES_PER_TRIANGLE,
        }
    }

    pub fn total(&self) -> u64 {
        self.film + self.output + self.scene
    }
}

/// Bytes this process can still have, and which limit says so; `None` when none is known.
pub fn available() -> Option<(u64, &'static str)> {
    [mem_available(), address_space_left(), cgroup_left()]
        .into_iter()
        .flatten()
        .min_by_key(|&(bytes, _)| bytes)
}

/// An error when `need` is more than `available`.
pub fn check(
    width: u32,
    height: u32,
    need: &MemoryNeed,
    available: Option<(u64, &'static str)>,
) -> Result<(), TraceError> {
    match available {
        Some((have, source)) if need.total() > have => Err(TraceError::Memory {
            message: format!(
                "a {width}x{height} render needs about {} (film {}, output image {}, \
                 scene and BVH {}), but only {} is available ({source}); render fewer pixels, \
                 or write PNG only (an EXR's layers need more)",
                size(need.total()),
                size(need.film),
                size(need.output),
                size(need.scene),
                size(have),
            ),
        }),
        _ => Ok(()),
    }
}

use crate::units::size_text as size;

/// The value in kB of `key:` in a `/proc` file of `key: value kB` lines, in bytes.
fn proc_kb(text: &str, key: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with(key))?;
    let kb: u64 = line[key.len()..]
        .trim_start_matches(':')
        .split_whitespace()
        .next()?
        .parse()
        .ok()?;
    Some(kb * 1024)
}

fn mem_available() -> Option<(u64, &'static str)> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    Some((
        proc_kb(&text, "MemAvailable")?,
        "MemAvailable in /proc/meminfo",
    ))
}

#[cfg(target_os = "linux")]
fn address_space_left() -> Option<(u64, &'static str)> {
    let mut limit = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: getrlimit only writes the struct it is given.
    if unsafe { libc::getrlimit(libc::RLIMIT_AS, &mut limit) } != 0
        || limit.rlim_cur == libc::RLIM_INFINITY
    {
        return None;
    }
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let used = proc_kb(&status, "VmSize")?;
    Some((
        limit.rlim_cur.saturating_sub(used),
        "address space left under RLIMIT_AS",
    ))
}

#[cfg(not(target_os = "linux"))]
fn address_space_left() -> Option<(u64, &'static str)> {
    None
}

/// cgroup v2: this process's group's `memory.max` less `memory.current`.
fn cgroup_left() -> Option<(u64, &'static str)> {
    let groups = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    let path = groups.lines().find_map(|l| l.strip_prefix("0::"))?;
    let dir = std::path::Path::new("/sys/fs/cgroup").join(path.trim_start_matches('/'));
    let read = |name: &str| std::fs::read_to_string(dir.join(name)).ok();
    let max: u64 = read("memory.max")?.trim().parse().ok()?; // "max" = no limit
    let current: u64 = read("memory.current")?.trim().parse().ok()?;
    Some((max.saturating_sub(current), "the cgroup's memory.max"))
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXR: FilmLayers = FilmLayers {
        sum_sq: true,
        aovs: true,
    };
    const PNG: FilmLayers = FilmLayers {
        sum_sq: false,
        aovs: false,
    };

    /// An 8192² EXR render needs its film and output; a PNG-only one much less; the message
    /// names the size and each part.
    #[test]
    fn need_is_counted_by_part_and_refused_by_name() {
        let exr = MemoryNeed::of(8192, 8192, EXR, 0, 1000);
        assert_eq!(exr.film, 8192 * 8192 * 128);
        assert_eq!(exr.output, 8192 * 8192 * 120);
        assert_eq!(exr.scene, 1000 * SCENE_BYTES_PER_TRIANGLE);
        let png = MemoryNeed::of(8192, 8192, PNG, 0, 1000);
        assert_eq!(png.film + png.output, 8192 * 8192 * 56);

        let err = check(
            8192,
            8192,
            &exr,
            Some((4 << 30, "MemAvailable in /proc/meminfo")),
        )
        .unwrap_err()
        .to_string();
        assert!(
            err.contains("8192x8192") && err.contains("15.5 GiB") && err.contains("4 GiB"),
            "{err}"
        );
        assert!(err.contains("MemAvailable"), "{err}");
        assert!(check(8192, 8192, &png, Some((4 << 30, "x"))).is_ok());
        assert!(check(8192, 8192, &exr, None).is_ok());
    }

    #[test]
    fn proc_values_are_read_in_bytes() {
        let text = "MemTotal:       16318412 kB\nMemAvailable:    1000 kB\n";
        assert_eq!(proc_kb(text, "MemAvailable"), Some(1_024_000));
        assert_eq!(proc_kb(text, "VmSize"), None);
        // This machine says something, and it is not zero.
        assert!(available().is_some_and(|(b, _)| b > 0));
    }
}
