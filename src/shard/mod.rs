//! Sharded renders that merge exactly: a shard (`illum render --samples A..B --tile I/N`)
//! writes a *partial* EXR holding each pixel's canonical pieces of its sample range
//! losslessly (`shard/partial.rs`), with header attributes identifying the render ([`ShardHeader`]);
//! [`merge`] checks that parts agree and cover every row and sample once, rebuilds the
//! canonical sums and converts them as the film does, so the merged image equals the
//! one-machine render bit for bit. See docs/distributed.md.

mod merge;
mod partial;

use std::hash::Hasher;
use std::path::PathBuf;

pub use merge::{Merged, merge};
pub use partial::{Partial, read_partial, write_partial};

use crate::image::ImageError;
use crate::scene::Scene;
use crate::trace::{Span, TraceOptions};

/// Rows `[r0, r1)` of tile `index` of `count` row bands over `height` rows (independent of
/// thread count and machine).
pub fn tile_rows(index: u32, count: u32, height: u32) -> (u32, u32) {
    let edge = |i: u32| (i as u64 * height as u64 / count.max(1) as u64) as u32;
    (edge(index), edge(index + 1))
}

/// What identifies the render a part belongs to, and which part it is.
#[derive(Debug, Clone, PartialEq)]
pub struct ShardHeader {
    /// FNV-1a of the scene as loaded, after command-line overrides (see [`scene_hash`]).
    pub scene_hash: u64,
    pub scene_name: String,
    pub seed: u64,
    pub width: u32,
    pub height: u32,
    /// Every other option that changes pixels, in words (max depth, clamp, ambient, lanes).
    pub settings: String,
    /// The full render's samples per pixel, N.
    pub spp: u32,
    pub samples: Span,
    /// Tile `I` of `N` row bands.
    pub tile: (u32, u32),
    /// The background's alpha (what a miss counts as).
    pub alpha_miss: f32,
    /// The camera, OpenGL's view and projection, column-major.
    pub view: [f32; 16],
    pub projection: [f32; 16],
    /// Wall time of the shard's process work (scene, BVH, tracing).
    pub seconds: f64,
}

impl ShardHeader {
    /// The header of a shard of `scene` rendered with `opts`; `lanes` is whether the tracer
    /// used SIMD lanes (their rounding differs from one path at a time).
    pub fn new(
        scene: &Scene,
        opts: &TraceOptions,
        samples: Span,
        tile: (u32, u32),
        lanes: bool,
    ) -> Self {
        let camera = &scene.camera;
        Self {
            scene_hash: scene_hash(scene),
            scene_name: scene.name.clone(),
            seed: opts.seed,
            width: scene.settings.width,
            height: scene.settings.height,
            settings: format!(
                "max_depth {}, clamp {:?}, keep_ambient {}, lanes {}",
                opts.max_depth, opts.clamp, opts.keep_ambient, lanes
            ),
            spp: opts.spp,
            samples,
            tile,
            alpha_miss: scene.settings.background.w,
            view: camera.view().to_cols_array(),
            projection: camera.projection(scene.settings.aspect()).to_cols_array(),
            seconds: 0.0,
        }
    }

    pub fn rows(&self) -> (u32, u32) {
        tile_rows(self.tile.0, self.tile.1, self.height)
    }
}

/// A stable hash of everything the scene holds (its `Debug` text: every number written so
/// that it reads back exactly).
pub fn scene_hash(scene: &Scene) -> u64 {
    let mut h = fnv::FnvHasher::default();
    h.write(format!("{scene:?}").as_bytes());
    h.finish()
}

#[derive(Debug, thiserror::Error)]
pub enum ShardError {
    #[error(transparent)]
    Image(#[from] ImageError),
    /// A part that is not a partial EXR of illum, or one with a bad field.
    #[error("{}: {message}", path.display())]
    Part { path: PathBuf, message: String },
    /// Parts of different renders.
    #[error("parts of different renders: {0}")]
    Mismatch(String),
    /// Ranges or tiles that overlap or leave a gap.
    #[error("parts do not cover the render once: {0}")]
    Coverage(String),
    #[error(transparent)]
    Trace(#[from] crate::trace::TraceError),
}
