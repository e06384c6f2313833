//! The converged image every method is measured against: given by the user, or rendered once by
//! the path tracer and cached as `reference-<hash>-<spp>spp.exr` in the output directory. The
//! hash covers the whole loaded scene (geometry, lights, materials, camera, size, depth, seed),
//! so a changed scene never reuses a stale reference.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::{BenchError, BenchOptions};
use crate::image::{Encoding, ExrOptions, Image, read_image, write_exr};
use crate::scene::Scene;
use crate::trace::{self, TraceOptions};

/// Added to the scene's seed for the reference, so its noise is independent of the sweep's
/// (which uses the scene's seed: equal seeds would share the first samples and understate the
/// error).
const REFERENCE_SEED_OFFSET: u64 = 0x9E37_79B9_7F4A_7C15;

/// 64-bit FNV-1a: stable across Rust versions and platforms, unlike `DefaultHasher`.
#[derive(Debug, Clone, Copy)]
pub struct Fnv1a(pub u64);

impl Default for Fnv1a {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl std::fmt::Write for Fnv1a {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        for b in s.bytes() {
            self.0 = (self.0 ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
        }
        Ok(())
    }
}

/// A stable hash of everything in the scene (through its `Debug` form, streamed, not stored).
pub fn scene_hash(scene: &Scene) -> u64 {
    let mut h = Fnv1a::default();
    write!(h, "{scene:?}").expect("hashing never fails");
    h.0
}

/// Where the cached reference for `scene` at `spp` lives in `dir`.
pub fn cached_path(scene: &Scene, spp: u32, dir: &Path) -> PathBuf {
    dir.join(format!("reference-{:016x}-{spp}spp.exr", scene_hash(scene)))
}

/// The reference's path and colour, and whether it was rendered now.
pub fn obtain(
    scene: &Scene,
    dir: &Path,
    options: &BenchOptions,
) -> Result<(PathBuf, Image, bool), BenchError> {
    let (w, h) = (scene.settings.width, scene.settings.height);
    let check_size = |path: &Path, image: &Image| {
        if (image.width, image.height) == (w, h) {
            Ok(())
        } else {
            Err(BenchError::Invalid {
                option: "reference",
                message: format!(
                    "{} is {}x{} but the scene renders at {w}x{h}",
                    path.display(),
                    image.width,
                    image.height
                ),
            })
        }
    };
    if let Some(path) = &options.reference {
        let image = read_image(path, Encoding::Linear)?.color;
        check_size(path, &image)?;
        return Ok((path.clone(), image, false));
    }
    if options.reference_spp == 0 {
        return Err(BenchError::Invalid {
            option: "reference_spp",
            message: "must be at least 1".into(),
        });
    }
    let path = cached_path(scene, options.reference_spp, dir);
    if path.exists() {
        let image = read_image(&path, Encoding::Linear)?.color;
        check_size(&path, &image)?;
        log::info!("using the cached reference {}", path.display());
        return Ok((path, image, false));
    }
    log::info!(
        "rendering the reference at {} spp into {}",
        options.reference_spp,
        path.display()
    );
    let opts = TraceOptions {
        spp: options.reference_spp,
        time_budget: None,
        target_error: None,
        threads: options.threads,
        seed: scene.settings.seed.wrapping_add(REFERENCE_SEED_OFFSET),
        progress: false,
        ..TraceOptions::from_scene(scene)
    };
    let out = trace::render(scene, &opts)?;
    write_exr(
        &out.rendered.color,
        &out.rendered.layers,
        &path,
        &ExrOptions::default(),
    )?;
    Ok((path, out.rendered.color, true))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hash_is_stable_and_sees_changes() {
        let scene = crate::scene::default_scene();
        assert_eq!(scene_hash(&scene), scene_hash(&scene.clone()));
        let mut moved = scene.clone();
        moved.lights[0].diffuse *= 0.95;
        assert_ne!(scene_hash(&scene), scene_hash(&moved));
        let mut bigger = scene.clone();
        bigger.settings.width += 1;
        assert_ne!(scene_hash(&scene), scene_hash(&bigger));
        let name = cached_path(&scene, 64, Path::new("d"));
        assert!(name.to_string_lossy().ends_with("-64spp.exr"), "{name:?}");
    }

    #[test]
    fn fnv1a_matches_the_published_vectors() {
        // From the FNV reference test suite.
        let hash = |s: &str| {
            let mut h = Fnv1a::default();
            h.write_str(s).unwrap();
            h.0
        };
        assert_eq!(hash(""), 0xcbf29ce484222325);
        assert_eq!(hash("a"), 0xaf63dc4c8601ec8c);
        assert_eq!(hash("foobar"), 0x85944171f73967e8);
    }
}
