//! The local model's half of the bench: every shading at every tessellation level, as the scene
//! sets it up and with the fitted global ambient, timed on one renderer.

use std::path::Path;
use std::time::Instant;

use super::ambient::{ambient_image, fit_ambient, with_global_ambient};
use super::tessellate::{can_tessellate, load_tessellated};
use super::{BenchError, BenchOptions, BenchRow, Errors, Method};
use crate::image::{Image, PngOptions, Rendered, write_png};
use crate::raster::{RasterError, Renderer};
use crate::scene::{Scene, Shading};

pub(super) enum LocalError {
    /// No Vulkan device: the bench goes on without the local model.
    Unavailable(RasterError),
    Bench(BenchError),
}

impl From<BenchError> for LocalError {
    fn from(e: BenchError) -> Self {
        LocalError::Bench(e)
    }
}

/// `scene` with every object drawn with `shading` (per-object overrides dropped).
pub(super) fn with_shading(scene: &Scene, shading: Shading) -> Scene {
    let mut s = scene.clone();
    s.settings.shading = shading;
    for object in &mut s.objects {
        object.shading = None;
    }
    s
}

/// Renders every configuration; the pictures at tessellation 1 go into `dir` as
/// `local-<shading>.png` and `local-<shading>-fitted.png`.
pub(super) fn sweep(
    scene: &Scene,
    scene_path: &Path,
    reference: &Image,
    dir: &Path,
    options: &BenchOptions,
) -> Result<Vec<BenchRow>, LocalError> {
    let mut renderer = Renderer::new(&options.raster).map_err(LocalError::Unavailable)?;
    let metric = |image: &Image| {
        Errors::of(image, reference).map_err(|source| BenchError::Metric {
            reference: scene_path.to_path_buf(),
            source,
        })
    };
    let mut factors = if can_tessellate(scene_path) {
        options.tessellation.clone()
    } else {
        vec![1.0]
    };
    // The scene's own meshes first, so that a factor that changes nothing is recorded as 1.
    factors.retain(|&f| f != 1.0);
    factors.insert(0, 1.0);
    let mut rows = Vec::new();
    let mut seen_triangles = Vec::new();
    for &factor in &factors {
        let mut tessellated = if factor == 1.0 || !can_tessellate(scene_path) {
            scene.clone()
        } else {
            load_tessellated(scene_path, factor).map_err(BenchError::from)?
        };
        // Keep the caller's overrides (size, ...) that the file does not carry.
        tessellated.settings = scene.settings.clone();
        let triangles: usize = tessellated
            .objects
            .iter()
            .map(|o| o.mesh.triangle_count())
            .sum();
        // Factors that change nothing (OBJ-only scenes, clamped counts) add no information.
        if seen_triangles.contains(&triangles) {
            continue;
        }
        seen_triangles.push(triangles);
        for &shading in &options.shadings {
            let shaded = with_shading(&tessellated, shading);
            let (seconds, image) = timed(&mut renderer, &shaded, options.local_repeats)?;
            let name = format!("{shading:?}").to_lowercase();
            if factor == 1.0 {
                picture(dir, &format!("local-{name}.png"), &image.color)?;
            }
            rows.push(BenchRow {
                method: Method::Local,
                shading: Some(shading),
                tessellation: Some(factor),
                triangles,
                spp: None,
                seconds,
                errors: metric(&image.color)?,
                ambient: None,
            });

            let one = render(
                &mut renderer,
                &with_global_ambient(&shaded, glam::Vec3::ONE),
            )?;
            let base = render(
                &mut renderer,
                &with_global_ambient(&shaded, glam::Vec3::ZERO),
            )?;
            let metric_error = |source| BenchError::Metric {
                reference: scene_path.to_path_buf(),
                source,
            };
            let a = ambient_image(&one.color, &base.color).map_err(metric_error)?;
            let g = fit_ambient(&a, &base.color, reference).map_err(metric_error)?;
            let fitted = with_global_ambient(&shaded, g);
            let (seconds, image) = timed(&mut renderer, &fitted, options.local_repeats)?;
            if factor == 1.0 {
                picture(dir, &format!("local-{name}-fitted.png"), &image.color)?;
            }
            log::info!(
                "local {shading:?} x{factor}: {triangles} triangles, fitted ambient {g}, {seconds:.4} s"
            );
            rows.push(BenchRow {
                method: Method::LocalFittedAmbient,
                shading: Some(shading),
                tessellation: Some(factor),
                triangles,
                spp: None,
                seconds,
                errors: metric(&image.color)?,
                ambient: Some(g),
            });
        }
    }
    Ok(rows)
}

fn picture(dir: &Path, name: &str, image: &Image) -> Result<(), BenchError> {
    Ok(write_png(image, dir.join(name), &PngOptions::default())?)
}

fn render(renderer: &mut Renderer, scene: &Scene) -> Result<Rendered, BenchError> {
    let gpu = renderer.upload(scene)?;
    Ok(renderer.render(&gpu)?.rendered)
}

/// One warm-up (pipeline creation for a new variant), then the median of `repeats` timed
/// upload + draw + read-back runs.
fn timed(
    renderer: &mut Renderer,
    scene: &Scene,
    repeats: usize,
) -> Result<(f64, Rendered), BenchError> {
    let mut image = render(renderer, scene)?;
    let mut times = Vec::new();
    for _ in 0..repeats.max(1) {
        let start = Instant::now();
        image = render(renderer, scene)?;
        times.push(start.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    Ok((times[times.len() / 2], image))
}
