//! illum renders one scene two ways and shows the difference: with OpenGL's fixed-function
//! *local* lighting model (ambient + diffuse + specular, on Vulkan) and with *global*
//! illumination from a CPU BVH path tracer. Both read the same [`Scene`].
//!
//! # Quick start
//!
//! Five verbs, re-exported here from the modules that hold them:
//!
//! | verb | function | returns |
//! | --- | --- | --- |
//! | load a scene | [`load`] (`.toml`, `.obj`, `.gltf`/`.glb`) or [`default_scene`] | [`Scene`] |
//! | render locally | [`render_local`] with [`RasterOptions`] | [`LocalRender`] |
//! | render globally | [`render_global`] with [`TraceOptions`] | [`GlobalRender`] |
//! | compare the two | [`compare()`] with [`CompareOptions`] | [`Comparison`] |
//! | check against a reference | [`check()`] / [`assert_check`] with a [`Check`] | [`Outcome`] |
//!
//! One rule for arguments everywhere: the thing acted on first (scene, render, image), then
//! the path, then the options. Every options struct has a `Default`. Both renders are a
//! [`Rendered`] (colour [`Image`] plus AOV [`Layer`]s) and their `stats`. A `check*` function
//! returns its outcome, passed or not, as `Ok`; an `assert*` function panics with it. glam, whose
//! types the API uses, is re-exported as [`glam`], so you need not pin its version yourself.
//!
//! ```
//! use illum::{Check, CheckOptions, CompareOptions, Metric, RasterOptions, TraceOptions};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! // Load: a file with `illum::load("scenes/cbox-area.toml")?`, or the built-in scene.
//! let mut scene = illum::default_scene();
//! (scene.settings.width, scene.settings.height) = (32, 24);
//!
//! // Render locally: OpenGL's fixed-function model on Vulkan (lavapipe when there is no GPU).
//! let local = illum::render_local(&scene, &RasterOptions::default())?;
//! // Render globally: the path tracer (the scene's settings, 16 samples a pixel).
//! let trace = TraceOptions { spp: 16, ..TraceOptions::from_scene(&scene) };
//! let global = illum::render_global(&scene, &trace)?;
//! assert_eq!(global.stats.spp_words(), "16 spp");
//!
//! // Check against a reference: the first run blesses it (`ILLUM_UPDATE_REFERENCES=1` does that
//! // in a test suite), the next compares.
//! let dir = tempfile::tempdir()?;
//! let reference = dir.path().join("default-local.png");
//! let bless = CheckOptions { update: true, ..CheckOptions::new(Metric::FlipMean, 0.01) };
//! illum::check(&local, &reference, &Check::Metric(bless))?;
//! let outcome = illum::assert_check(&local, &reference, &Check::default());
//! println!("{outcome}");
//!
//! // Compare local with global: metrics, difference maps, the fitted ambient, a report.
//! let comparison = illum::compare(&scene, &CompareOptions { trace, ..CompareOptions::default() })?;
//! println!("FLIP mean {:.3}", comparison.flip.mean);
//! comparison.write(dir.path().join("report"))?;
//! # Ok(())
//! # }
//! ```
//!
//! The same is `examples/quick_start.rs` (`cargo run --example quick_start`). For the
//! statistical test of path-traced renders see [`testing`]; for files, [`image`].

/// The README's Rust example, compiled by `cargo test` as a doc test so it keeps up with the API.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeExample;

pub mod benchmark;
pub mod check;
pub mod compare;
pub mod heap_tuning;
pub mod huge_pages;
pub mod image;
pub mod manifest;
pub mod raster;
pub mod scene;
pub mod shading;
pub mod shard;
pub mod testing;
pub mod trace;
mod units;
pub mod view;

/// The vector and matrix crate of illum's API (`Vec3`, `Vec4`, `Mat4`, …), re-exported so
/// that your glam is illum's.
pub use glam;

pub use compare::{CompareError, CompareOptions, Comparison, compare};
pub use image::{Image, ImageError, Layer, Rendered};
pub use raster::{LocalRender, LocalStats, RasterError, RasterOptions, render as render_local};
pub use scene::{Scene, SceneError, default_scene, load_scene as load};
pub use testing::{
    Check, CheckOptions, ImageTestError, Metric, Outcome, StatisticalOptions, assert_check, check,
};
pub use trace::{GlobalRender, TraceError, TraceOptions, TraceStats, render as render_global};
