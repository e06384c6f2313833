//! Writing a [`Comparison`] into a directory: images, `summary.json` and `report.html`, every
//! file atomically.

use std::io::Write;
use std::path::{Path, PathBuf};

use super::colorbar::{difference_color, difference_ticks, flip_ticks, magma, with_colorbar};
use super::report::WriteOptions;
use super::summary::{
    GlobalSummary, LocalSummary, MetricsSummary, PartsSummary, ReferenceSummary, ShadowSummary,
    Summary, Timings,
};
use super::{CompareError, Comparison, report};
use crate::image::metrics::mean_luminance;
use crate::image::{
    ExrOptions, Image, ImageError, Layer, PngOptions, write_atomic, write_exr, write_png,
};

/// The PNG files [`Comparison::write`] writes, in the order the report shows them.
pub const PNG_FILES: [&str; 10] = [
    "local.png",
    "global.png",
    "difference.png",
    "flip.png",
    "local-direct.png",
    "local-ambient.png",
    "global-direct.png",
    "global-indirect.png",
    "shadow-mask.png",
    "local-fitted.png",
];

fn layer(name: &str, image: &Image) -> Layer {
    Layer {
        name: name.into(),
        channels: ["R", "G", "B"].map(String::from).to_vec(),
        data: image
            .pixels
            .iter()
            .flat_map(|p| p.truncate().to_array())
            .collect(),
    }
}

impl Comparison {
    /// The numbers of `summary.json`.
    pub fn summary(&self) -> Summary {
        let s = &self.global_stats;
        let lum = |img: &Image| mean_luminance(img).unwrap_or(f64::NAN);
        let shadow = &self.shadow;
        Summary {
            scene: self.scene.name.clone(),
            width: self.scene.settings.width,
            height: self.scene.settings.height,
            local: LocalSummary {
                shading: self.scene.settings.shading,
                scene_ambient: self.scene.light_model.ambient.to_array(),
                time_s: self.local.time.as_secs_f64(),
                all_renders_s: self.local.total_time.as_secs_f64(),
            },
            global: GlobalSummary {
                spp_mean: s.spp_mean,
                spp_min: s.spp_min,
                spp_max: s.spp_max,
                max_depth: self.scene.settings.max_depth,
                seed: self.seed,
                time_s: s.time.as_secs_f64(),
                rays_per_s: s.rays_per_s,
                rel_error: s.rel_error,
                stop: s.stop.words(s.spp_max),
            },
            local_vs_global: MetricsSummary::new("local", "global", &self.metrics),
            reference: self
                .reference
                .as_ref()
                .map(|(file, l, g)| ReferenceSummary {
                    file: file.clone(),
                    local: MetricsSummary::new("local", file, l),
                    global: MetricsSummary::new("global", file, g),
                }),
            ambient_fit: self.fit.clone(),
            parts: PartsSummary {
                local_direct: lum(&self.local.direct),
                local_ambient: lum(&self.local.ambient),
                global_direct: lum(&self.global_direct),
                global_indirect: lum(&self.global_indirect),
            },
            shadow: ShadowSummary {
                lights: shadow.lights,
                surface_pixels: shadow.surface_pixels,
                shadowed_pixels: shadow.shadowed_pixels,
                shadowed_fraction: if shadow.surface_pixels > 0 {
                    shadow.shadowed_pixels as f64 / shadow.surface_pixels as f64
                } else {
                    0.0
                },
            },
            difference_scale: self.difference_scale,
            timings: Timings {
                local_s: self.timings.local.as_secs_f64(),
                global_s: self.timings.global.as_secs_f64(),
                shadow_s: self.timings.shadow.as_secs_f64(),
                metrics_s: self.timings.metrics.as_secs_f64(),
                total_s: self.timings.total.as_secs_f64(),
            },
        }
    }

    /// Writes every output into `dir` (created if missing) and returns the paths written:
    /// the PNGs of `PNG_FILES`, `local.exr` (HDR, with `direct`, `ambient` and
    /// `ambient_probe` layers), `global.exr` (with the tracer's layers), `summary.json` and
    /// `report.html` (the PNGs embedded).
    pub fn write(&self, dir: impl AsRef<Path>) -> Result<Vec<PathBuf>, CompareError> {
        self.write_with(dir, &WriteOptions::default())
    }

    /// [`Comparison::write`] with the render PNGs in `options.display` and the report's
    /// "reproduce" block naming `options.command_line`.
    pub fn write_with(
        &self,
        dir: impl AsRef<Path>,
        options: &WriteOptions,
    ) -> Result<Vec<PathBuf>, CompareError> {
        let dir = dir.as_ref();
        std::fs::create_dir_all(dir).map_err(|source| CompareError::Io {
            path: dir.to_path_buf(),
            action: "create the output directory",
            source,
        })?;
        let maps = PngOptions::default();
        let d = options.display;
        let renders = PngOptions {
            exposure: d.exposure,
            tonemap: d.tonemap,
            encoding: d.encoding,
            ..PngOptions::default()
        };
        let mut wrote = Vec::new();
        let flip_map = with_colorbar(
            &crate::image::metrics::flip_heatmap(&self.flip.map),
            magma,
            &flip_ticks(),
        );
        let difference = with_colorbar(
            &self.difference,
            difference_color,
            &difference_ticks(self.difference_scale),
        );
        let images: [&Image; 10] = [
            &self.local.clamped,
            &self.global.color,
            &difference,
            &flip_map,
            &self.local.direct,
            &self.local.ambient,
            &self.global_direct,
            &self.global_indirect,
            &self.shadow.image,
            &self.fitted,
        ];
        for (name, image) in PNG_FILES.iter().zip(images) {
            let path = dir.join(name);
            let is_map = ["difference.png", "flip.png", "shadow-mask.png"].contains(name);
            write_png(image, &path, if is_map { &maps } else { &renders })?;
            wrote.push(path);
        }
        let exr = ExrOptions::default();
        let local_layers = [
            layer("direct", &self.local.direct),
            layer("ambient", &self.local.ambient),
            layer("ambient_probe", &self.local.probe),
        ];
        let path = dir.join("local.exr");
        write_exr(&self.local.hdr, &local_layers, &path, &exr)?;
        wrote.push(path);
        let path = dir.join("global.exr");
        write_exr(&self.global.color, &self.global.layers, &path, &exr)?;
        wrote.push(path);

        let summary = self.summary();
        let path = dir.join("summary.json");
        let json = serde_json::to_string_pretty(&summary).map_err(|e| ImageError::Io {
            path: path.clone(),
            action: "serialise the summary",
            source: std::io::Error::other(e),
        })?;
        write_text(&path, &json)?;
        wrote.push(path);

        let path = dir.join("report.html");
        let html = report::html(self, &summary, options)?;
        write_text(&path, &html)?;
        wrote.push(path);
        Ok(wrote)
    }
}

fn write_text(path: &Path, text: &str) -> Result<(), ImageError> {
    write_atomic(path, |w| {
        w.write_all(text.as_bytes())
            .map_err(|source| ImageError::Io {
                path: path.to_path_buf(),
                action: "write",
                source,
            })
    })
}
