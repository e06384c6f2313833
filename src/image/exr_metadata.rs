//! How an EXR was made, as header attributes that tev, Blender, Nuke and OpenEXR's `exrheader`
//! show: software, command line, scene, renderer, seed, samples per pixel, render time, date
//! and the camera.
//!
//! | attribute | type | holds |
//! | --- | --- | --- |
//! | `software` | string | e.g. `illum 0.1.0` (OpenEXR's standard attribute) |
//! | `capDate`, `utcOffset` | string, float | when it was written, `YYYY:MM:DD hh:mm:ss` in UTC, offset 0 |
//! | `commandLine` | string | the arguments, each quoted when it needs it |
//! | `scene`, `renderer` | string | the scene's name; `local` or `global` |
//! | `seed` | string | the path tracer's seed (a u64, which no EXR number type holds) |
//! | `sppMin`, `sppMax`, `sppMean` | int, int, float | samples per pixel over the image |
//! | `renderTimeSeconds` | float | wall time of the render (pbrt-v4's name) |
//! | `worldToCamera`, `worldToNDC` | m44f | the camera, in OpenEXR's conventions (below) |
//!
//! Strings are written as UTF-8. OpenEXR's matrices act on row vectors (`p' = p · M`, the
//! translation in the last row) and its camera space is left-handed: x right, y up, **z
//! forward**. So `worldToCamera` is OpenGL's view matrix with z negated, and `worldToNDC`
//! maps a world point to the image plane with (0, 0) at the top-left corner and (1, 1) at the
//! bottom-right (x and y after the division by w; z is OpenGL's window depth in [0, 1]).

use std::path::Path;
use std::time::SystemTime;

use ::exr::meta::attribute::{AttributeValue, Text};
use ::exr::prelude as x;
use glam::{Mat4, Vec3, Vec4};

use super::ImageError;

/// Samples per pixel over an image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SppRange {
    pub min: u32,
    pub mean: f64,
    pub max: u32,
}

/// The camera that made an image, in OpenGL's terms: `view` maps world to eye space
/// (right-handed, looking down −z), `projection` eye to clip space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraMatrices {
    pub view: Mat4,
    pub projection: Mat4,
}

impl CameraMatrices {
    /// OpenEXR's `worldToCamera`, as a column-vector matrix (z forward).
    pub fn world_to_camera(&self) -> Mat4 {
        Mat4::from_scale(Vec3::new(1.0, 1.0, -1.0)) * self.view
    }

    /// OpenEXR's `worldToNDC`, as a column-vector matrix: clip space's x, y ∈ [−1, 1] (y up)
    /// to [0, 1] with y down, z ∈ [−1, 1] to [0, 1].
    pub fn world_to_ndc(&self) -> Mat4 {
        let ndc_from_clip = Mat4::from_cols(
            Vec4::new(0.5, 0.0, 0.0, 0.0),
            Vec4::new(0.0, -0.5, 0.0, 0.0),
            Vec4::new(0.0, 0.0, 0.5, 0.0),
            Vec4::new(0.5, 0.5, 0.5, 1.0),
        );
        ndc_from_clip * self.projection * self.view
    }
}

/// What an EXR's header says about how it was made; every field is optional.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ExrMetadata {
    pub software: Option<String>,
    pub command_line: Option<String>,
    pub scene: Option<String>,
    pub renderer: Option<String>,
    pub seed: Option<u64>,
    pub spp: Option<SppRange>,
    pub render_seconds: Option<f64>,
    /// Written as `capDate` to the second, in UTC.
    pub date: Option<SystemTime>,
    pub camera: Option<CameraMatrices>,
}

impl ExrMetadata {
    /// `software` = `illum VERSION`, `commandLine` = this process's arguments, `date` = now.
    pub fn for_this_process() -> Self {
        Self {
            software: Some(format!("illum {}", env!("CARGO_PKG_VERSION"))),
            command_line: Some(command_line(std::env::args())),
            date: Some(SystemTime::now()),
            ..Self::default()
        }
    }

    /// Puts every field that is set into `attributes`.
    pub(super) fn apply(&self, attributes: &mut x::LayerAttributes) {
        let text = |s: &str| Text::from_slice_unchecked(s.as_bytes());
        attributes.software_name = self.software.as_deref().map(text);
        if let Some(date) = self.date {
            // "2026-12-17T18:40:00Z" -> "2026:12:17 18:40:00", as OpenEXR's capDate wants.
            let iso = humantime::format_rfc3339_seconds(date).to_string();
            let cap = iso
                .trim_end_matches('Z')
                .replace(['-'], ":")
                .replace('T', " ");
            attributes.capture_date = Some(text(&cap));
            attributes.utc_offset = Some(0.0);
        }
        if let Some(camera) = &self.camera {
            attributes.world_to_camera = Some(camera.world_to_camera().to_cols_array());
            attributes.world_to_normalized_device = Some(camera.world_to_ndc().to_cols_array());
        }
        let mut other = |name: &str, value: AttributeValue| {
            attributes.other.insert(text(name), value);
        };
        let strings = [
            ("commandLine", &self.command_line),
            ("scene", &self.scene),
            ("renderer", &self.renderer),
        ];
        for (name, value) in strings {
            if let Some(v) = value {
                other(name, AttributeValue::Text(text(v)));
            }
        }
        if let Some(seed) = self.seed {
            other("seed", AttributeValue::Text(text(&seed.to_string())));
        }
        if let Some(spp) = self.spp {
            let int = |v: u32| AttributeValue::I32(v.min(i32::MAX as u32) as i32);
            other("sppMin", int(spp.min));
            other("sppMax", int(spp.max));
            other("sppMean", AttributeValue::F32(spp.mean as f32));
        }
        if let Some(t) = self.render_seconds {
            other("renderTimeSeconds", AttributeValue::F32(t as f32));
        }
    }
}

/// Reads the metadata of an EXR's first part (the header only, not the pixels). Matrices come
/// back in OpenEXR's conventions as [`ExrMetadata::camera`] cannot be recovered from them
/// alone: see [`read_exr_matrices`].
pub fn read_exr_metadata(path: &Path) -> Result<ExrMetadata, ImageError> {
    let attributes = first_part_attributes(path)?;
    let string = |t: &Text| String::from_utf8_lossy(t.as_slice()).into_owned();
    let other = |name: &str| {
        attributes
            .other
            .get(&Text::from_slice_unchecked(name.as_bytes()))
    };
    let other_string = |name: &str| match other(name) {
        Some(AttributeValue::Text(t)) => Some(string(t)),
        _ => None,
    };
    let int = |name: &str| match other(name) {
        Some(AttributeValue::I32(v)) => u32::try_from(*v).ok(),
        _ => None,
    };
    let spp = match (int("sppMin"), other("sppMean"), int("sppMax")) {
        (Some(min), Some(AttributeValue::F32(mean)), Some(max)) => Some(SppRange {
            min,
            mean: *mean as f64,
            max,
        }),
        _ => None,
    };
    Ok(ExrMetadata {
        software: attributes.software_name.as_ref().map(string),
        command_line: other_string("commandLine"),
        scene: other_string("scene"),
        renderer: other_string("renderer"),
        seed: other_string("seed").and_then(|s| s.parse().ok()),
        spp,
        render_seconds: match other("renderTimeSeconds") {
            Some(AttributeValue::F32(t)) => Some(*t as f64),
            _ => None,
        },
        date: attributes
            .capture_date
            .as_ref()
            .and_then(|t| parse_cap_date(&string(t))),
        camera: None,
    })
}

/// The `worldToCamera` and `worldToNDC` matrices of an EXR's first part, as column-vector
/// matrices (see the module's notes on OpenEXR's conventions).
pub fn read_exr_matrices(path: &Path) -> Result<(Option<Mat4>, Option<Mat4>), ImageError> {
    let attributes = first_part_attributes(path)?;
    Ok((
        attributes
            .world_to_camera
            .map(|m| Mat4::from_cols_array(&m)),
        attributes
            .world_to_normalized_device
            .map(|m| Mat4::from_cols_array(&m)),
    ))
}

fn first_part_attributes(path: &Path) -> Result<x::LayerAttributes, ImageError> {
    let meta =
        ::exr::meta::MetaData::read_from_file(path, false).map_err(|source| ImageError::Exr {
            path: path.to_path_buf(),
            action: "decoding",
            source,
        })?;
    Ok(meta
        .headers
        .into_iter()
        .next()
        .map(|h| h.own_attributes)
        .unwrap_or_default())
}

/// `YYYY:MM:DD hh:mm:ss` (UTC) back to a time.
fn parse_cap_date(cap: &str) -> Option<SystemTime> {
    let (date, time) = cap.split_once(' ')?;
    humantime::parse_rfc3339(&format!("{}T{time}Z", date.replace(':', "-"))).ok()
}

/// The arguments as one line a POSIX shell reads back (quoted by `shlex`); an argument with
/// a NUL byte, which no shell can pass, is dropped.
pub fn command_line(args: impl IntoIterator<Item = String>) -> String {
    let args: Vec<String> = args.into_iter().filter(|a| !a.contains('\0')).collect();
    shlex::try_join(args.iter().map(String::as_str)).unwrap_or_default()
}
