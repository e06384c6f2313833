//! Run time against error (`illum bench`): what each way of drawing a scene costs and how far
//! its image is from converged global illumination.
//!
//! - The path tracer at 1, 2, 4, … spp up to a budget (samples or seconds): wall time of each
//!   render (BVH build included) and its error against a high-spp reference, given or rendered
//!   once and cached ([`reference`](mod@reference)).
//! - The local model (Vulkan) with flat, Gouraud and Phong shading at several tessellation levels
//!   ([`tessellate`]), as the scene sets it up and with the fitted global ambient ([`ambient`]).
//!   Its time is the median of a few upload + draw + read-back runs after a warm-up, on a
//!   renderer created once (instance, device and pipeline creation are not counted).
//!
//! Errors are RMSE and relative MSE of the linear values and mean FLIP of the displayed values,
//! against the reference. Local renders are unclamped (HDR) so that they are comparable with
//! the path tracer's radiance and so that the ambient fit is exact (the image is affine in the
//! ambient). [`write_report`] writes `bench.csv` and the time-against-error chart
//! (`bench.png`, `bench.svg`; [`chart`]).

pub mod ambient;
pub mod chart;
mod local;
pub mod reference;
mod report;
pub mod tessellate;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

pub use ambient::fit_ambient;
pub use report::{CSV_HEADER, write_csv, write_report};

use crate::image::metrics::{FlipOptions, MetricError, flip, relative_mse, rmse};
use crate::image::{Image, ImageError};
use crate::raster::RasterError;
use crate::scene::{Scene, SceneError, Shading};
use crate::trace::{self, TraceError, TraceOptions};

/// What `illum bench` measures and how far it goes.
#[derive(Debug, Clone)]
pub struct BenchOptions {
    /// The path tracer's sweep stops before exceeding this many samples per pixel.
    pub max_spp: u32,
    /// … or before its renders add up to more than this (the next one is predicted at twice the
    /// last).
    pub time_budget: Option<Duration>,
    /// A converged image to measure against (EXR, or PNG decoded as linear); `None` renders one
    /// at `reference_spp` and caches it in the output directory.
    pub reference: Option<PathBuf>,
    pub reference_spp: u32,
    /// Tessellation factors for the local model (1 = the scene's own meshes).
    pub tessellation: Vec<f64>,
    pub shadings: Vec<Shading>,
    /// Include the local model at all (needs a Vulkan device).
    pub local: bool,
    /// Timed runs per local configuration (the median is kept), after one warm-up.
    pub local_repeats: usize,
    pub raster: crate::raster::RasterOptions,
    /// Path tracer worker threads (`None`: every core).
    pub threads: Option<usize>,
}

impl Default for BenchOptions {
    fn default() -> Self {
        Self {
            max_spp: 256,
            time_budget: Some(Duration::from_secs(30)),
            reference: None,
            reference_spp: 1024,
            tessellation: vec![0.25, 0.5, 1.0, 2.0],
            shadings: vec![Shading::Flat, Shading::Gouraud, Shading::Phong],
            local: true,
            local_repeats: 3,
            raster: crate::raster::RasterOptions {
                clamp: false,
                validation: false,
                ..crate::raster::RasterOptions::default()
            },
            threads: None,
        }
    }
}

/// Which way of rendering a row measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    PathTracer,
    /// The local model with the scene's own global ambient.
    Local,
    /// The local model with the least-squares global ambient ([`fit_ambient`]).
    LocalFittedAmbient,
}

impl Method {
    pub fn name(self) -> &'static str {
        match self {
            Method::PathTracer => "path-tracer",
            Method::Local => "local",
            Method::LocalFittedAmbient => "local-fitted-ambient",
        }
    }
}

/// Error of one image against the reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Errors {
    pub rmse: f64,
    pub relmse: f64,
    /// Mean FLIP.
    pub flip: f64,
}

impl Errors {
    pub fn of(test: &Image, reference: &Image) -> Result<Self, MetricError> {
        Ok(Self {
            rmse: rmse(test, reference)?.all,
            relmse: relative_mse(test, reference)?.all,
            flip: flip(test, reference, &FlipOptions::default())?.mean,
        })
    }
}

/// One measurement: a CSV row and a chart point.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchRow {
    pub method: Method,
    /// Local rows: the shading; `None` for the path tracer.
    pub shading: Option<Shading>,
    /// Local rows: the tessellation factor (1 = the scene's meshes).
    pub tessellation: Option<f64>,
    pub triangles: usize,
    /// Path tracer rows: samples per pixel.
    pub spp: Option<u32>,
    pub seconds: f64,
    pub errors: Errors,
    /// Fitted-ambient rows: the global ambient used.
    pub ambient: Option<glam::Vec3>,
}

/// Everything one run measured.
#[derive(Debug, Clone)]
pub struct BenchReport {
    pub scene: String,
    pub width: u32,
    pub height: u32,
    /// The reference the errors are measured against, and whether it was rendered now.
    pub reference: PathBuf,
    pub reference_rendered: bool,
    pub rows: Vec<BenchRow>,
    /// Why the local model was left out, if it was.
    pub local_skipped: Option<String>,
}

#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error(transparent)]
    Image(#[from] ImageError),
    #[error("path tracer: {0}")]
    Trace(#[from] TraceError),
    #[error("local renderer: {0}")]
    Raster(#[from] RasterError),
    #[error("{}: cannot compare with the renders: {source}", reference.display())]
    Metric {
        reference: PathBuf,
        #[source]
        source: MetricError,
    },
    #[error("{}: {action}: {source}", path.display())]
    Io {
        path: PathBuf,
        action: &'static str,
        #[source]
        source: std::io::Error,
    },
    #[error("chart {}: {message}", path.display())]
    Chart { path: PathBuf, message: String },
    #[error("bench option `{option}`: {message}")]
    Invalid {
        option: &'static str,
        message: String,
    },
}

/// Measures `scene` (loaded from `scene_path`, which the tessellation sweep re-reads) and writes
/// the reference cache into `dir`; [`write_report`] writes the CSV and chart.
pub fn run(
    scene: &Scene,
    scene_path: &Path,
    dir: &Path,
    options: &BenchOptions,
) -> Result<BenchReport, BenchError> {
    if options.max_spp == 0 {
        return Err(BenchError::Invalid {
            option: "max_spp",
            message: "must be at least 1".into(),
        });
    }
    std::fs::create_dir_all(dir).map_err(|source| BenchError::Io {
        path: dir.to_path_buf(),
        action: "create the output directory",
        source,
    })?;
    let (reference_path, reference, reference_rendered) = reference::obtain(scene, dir, options)?;
    crate::image::write_png(
        &reference,
        dir.join("reference.png"),
        &crate::image::PngOptions::default(),
    )?;
    let metric_error = |source| BenchError::Metric {
        reference: reference_path.clone(),
        source,
    };
    let mut rows = global_sweep(scene, &reference, options, &metric_error)?;
    let mut local_skipped = None;
    if options.local {
        match local::sweep(scene, scene_path, &reference, dir, options) {
            Ok(local_rows) => rows.extend(local_rows),
            Err(local::LocalError::Unavailable(e)) => {
                log::warn!("local model left out: {e}");
                local_skipped = Some(e.to_string());
            }
            Err(local::LocalError::Bench(e)) => return Err(e),
        }
    }
    Ok(BenchReport {
        scene: scene.name.clone(),
        width: scene.settings.width,
        height: scene.settings.height,
        reference: reference_path,
        reference_rendered,
        rows,
        local_skipped,
    })
}

/// The path tracer at 1, 2, 4, … spp within the budget; its seed is the scene's, the cached
/// reference's is another, so their noise is independent.
fn global_sweep(
    scene: &Scene,
    reference: &Image,
    options: &BenchOptions,
    metric_error: &dyn Fn(MetricError) -> BenchError,
) -> Result<Vec<BenchRow>, BenchError> {
    let mut rows = Vec::new();
    let mut spent = Duration::ZERO;
    let mut spp = 1u32;
    let mut last = Duration::ZERO;
    while spp <= options.max_spp {
        if let Some(budget) = options.time_budget
            && !rows.is_empty()
            && spent + 2 * last > budget
        {
            break;
        }
        let opts = TraceOptions {
            spp,
            time_budget: None,
            target_error: None,
            threads: options.threads,
            adaptive: None,
            progress: false,
            ..TraceOptions::from_scene(scene)
        };
        let start = Instant::now();
        let out = trace::render(scene, &opts)?;
        last = start.elapsed();
        spent += last;
        let errors = Errors::of(&out.rendered.color, reference).map_err(metric_error)?;
        log::info!(
            "path tracer {spp} spp: {:.3} s, rmse {:.5}",
            last.as_secs_f64(),
            errors.rmse
        );
        rows.push(BenchRow {
            method: Method::PathTracer,
            shading: None,
            tessellation: None,
            triangles: out.stats.triangles,
            spp: Some(spp),
            seconds: last.as_secs_f64(),
            errors,
            ambient: None,
        });
        spp = match spp.checked_mul(2) {
            Some(next) => next,
            None => break,
        };
    }
    Ok(rows)
}
