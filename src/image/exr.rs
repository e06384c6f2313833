//! OpenEXR files: linear colour (RGB or RGBA, float32 or half) plus named extra layers, and back.
//!
//! Everything goes into one part with flat channel names, the layout most tools read: colour as
//! `R`, `G`, `B` (and `A`), each [`Layer`] as `name.channel` (`normal.X`, `variance.R`, ...). A
//! one-channel layer whose channel is named like the layer (`Z` in layer `Z`) is written bare as
//! `Z`. Compression is ZIP (16 scan lines), lossless. Values are written as they are: no exposure,
//! tone map or clamp, except that no channel ever holds NaN or ∞: a value beyond the format's
//! largest finite number (`f32::MAX`, or 65504 in half) is held at it with its sign, NaN is
//! written as 0, and one warning names the file and how many values were held.
//!
//! Reading accepts single- and multi-part files. The first part is the main one (what viewers
//! show) and its channel names are taken as they are; in every later part the part's name becomes
//! the prefix of its channels (`depth` part, channel `Z` -> layer `depth`, channel `Z`). Colour
//! is `R`, `G`, `B` (or a grey `Y`), alpha `A` (1 when absent); every other channel is grouped
//! into a [`Layer`] by the text before its last `.`. Channels of a layer come back in the order
//! R, G, B, A, X, Y, Z, W, then alphabetically (EXR itself stores them sorted).
//!
//! The path tracer's layers are listed in docs/conventions.md. Two of them have a fixed meaning
//! that the statistical test relies on: [`SAMPLE_VARIANCE_LAYER`](super::SAMPLE_VARIANCE_LAYER)
//! (`variance.R`, `.G`, `.B`: the unbiased variance of one sample, not of the pixel's mean) and
//! [`SAMPLE_COUNT_LAYER`](super::SAMPLE_COUNT_LAYER) (`samples.N`: the sample count).

use std::collections::BTreeMap;
use std::path::Path;

use ::exr::prelude as x;
use ::exr::prelude::{ReadChannels, ReadLayers, WritableImage};
use glam::Vec4;

use super::atomic::write_atomic;
use super::exr_metadata::ExrMetadata;
use super::png::check_layout;
use super::{Image, ImageError, Layer, Rendered};

/// Sample type of every channel in the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ExrPrecision {
    /// 32-bit float: exact for everything the renderers produce.
    #[default]
    F32,
    /// 16-bit half float: about 3 significant digits, max 65504; half the size.
    F16,
}

/// What [`write_exr`] stores.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ExrOptions {
    pub precision: ExrPrecision,
    /// Store the alpha channel `A` as well as `R`, `G`, `B`.
    pub alpha: bool,
    /// Header attributes saying how the image was made.
    pub metadata: ExrMetadata,
}

/// Writes colour and extra layers to `path` as an EXR, atomically (see [`write_atomic`]).
pub fn write_exr(
    color: &Image,
    layers: &[Layer],
    path: impl AsRef<Path>,
    options: &ExrOptions,
) -> Result<(), ImageError> {
    let path = path.as_ref();
    write_atomic(path, |writer| {
        let channels = channel_list(path, color, layers, options)?;
        let size = (color.width as usize, color.height as usize);
        let mut attributes = x::LayerAttributes::default();
        options.metadata.apply(&mut attributes);
        let layer = x::Layer::new(
            size,
            attributes,
            x::Encoding::SMALL_LOSSLESS,
            x::AnyChannels::sort(channels.into()),
        );
        x::Image::from_layer(layer)
            .write()
            .to_buffered(writer)
            .map_err(|source| ImageError::Exr {
                path: path.to_path_buf(),
                action: "encoding",
                source,
            })
    })
}

/// Validates the inputs and builds one EXR channel per colour and layer channel.
fn channel_list(
    path: &Path,
    color: &Image,
    layers: &[Layer],
    options: &ExrOptions,
) -> Result<Vec<x::AnyChannel<x::FlatSamples>>, ImageError> {
    check_layout(path, color)?;
    let pixels = color.pixels.len();
    let mut held = Held::default();
    let mut samples = |values: Vec<f32>| held.samples(values, options.precision);
    let mut names = std::collections::HashSet::new();
    let mut channel = |name: String, values: Vec<f32>, layer: &str| {
        let layer_error = |reason: String| ImageError::Layer {
            path: path.to_path_buf(),
            layer: layer.to_string(),
            reason,
        };
        let text = x::Text::new_or_none(&name)
            .ok_or_else(|| layer_error(format!("channel name `{name}` is not Latin-1 text")))?;
        if !names.insert(name.clone()) {
            return Err(layer_error(format!("channel `{name}` appears twice")));
        }
        Ok(x::AnyChannel::new(text, samples(values)))
    };
    let mut list = Vec::new();
    let colour_channels = if options.alpha { 4 } else { 3 };
    for (c, name) in ["R", "G", "B", "A"]
        .into_iter()
        .enumerate()
        .take(colour_channels)
    {
        let values = color.pixels.iter().map(|p| p[c]).collect();
        list.push(channel(name.to_string(), values, "colour")?);
    }
    for layer in layers {
        let layer_error = |reason: String| ImageError::Layer {
            path: path.to_path_buf(),
            layer: layer.name.clone(),
            reason,
        };
        if layer.name.is_empty() {
            return Err(layer_error("a layer needs a name".into()));
        }
        if layer.channels.is_empty() {
            return Err(layer_error("a layer needs at least one channel".into()));
        }
        if let Some(bad) = layer
            .channels
            .iter()
            .find(|c| c.is_empty() || c.contains('.'))
        {
            return Err(layer_error(format!(
                "channel name `{bad}` must be non-empty and contain no `.`"
            )));
        }
        let n = layer.channels.len();
        if layer.data.len() != n * pixels {
            return Err(layer_error(format!(
                "holds {} values, but {n} channel(s) x {pixels} pixels need {}",
                layer.data.len(),
                n * pixels
            )));
        }
        for (c, channel_name) in layer.channels.iter().enumerate() {
            let full = if n == 1 && *channel_name == layer.name {
                layer.name.clone()
            } else {
                format!("{}.{channel_name}", layer.name)
            };
            let values = layer.data.iter().skip(c).step_by(n).copied().collect();
            list.push(channel(full, values, &layer.name)?);
        }
    }
    held.warn(path, options.precision);
    Ok(list)
}

/// Counts of values that [`Held::samples`] changed to keep a file finite.
#[derive(Debug, Default, PartialEq, Eq)]
struct Held {
    /// Beyond the largest finite value (∞ included), held at it.
    beyond: u64,
    nan: u64,
}

impl Held {
    /// One channel's samples in `precision`, every value finite.
    fn samples(&mut self, mut values: Vec<f32>, precision: ExrPrecision) -> x::FlatSamples {
        let max = match precision {
            ExrPrecision::F32 => f32::MAX,
            ExrPrecision::F16 => x::f16::MAX.to_f32(),
        };
        for v in &mut values {
            if v.is_nan() {
                self.nan += 1;
                *v = 0.0;
            } else if v.abs() > max {
                self.beyond += 1;
                *v = v.clamp(-max, max);
            }
        }
        match precision {
            ExrPrecision::F32 => x::FlatSamples::F32(values),
            ExrPrecision::F16 => {
                x::FlatSamples::F16(values.into_iter().map(x::f16::from_f32).collect())
            }
        }
    }

    /// One warning for the file, when anything was held.
    fn warn(&self, path: &Path, precision: ExrPrecision) {
        if self.beyond == 0 && self.nan == 0 {
            return;
        }
        let (kind, max) = match precision {
            ExrPrecision::F32 => ("32-bit float", "3.4028235e38"),
            ExrPrecision::F16 => ("half", "65504"),
        };
        let mut what = Vec::new();
        if self.beyond > 0 {
            what.push(format!(
                "{} value(s) beyond the largest finite {kind} held at ±{max}",
                self.beyond
            ));
        }
        if self.nan > 0 {
            what.push(format!("{} NaN value(s) written as 0", self.nan));
        }
        log::warn!("{}: {}", path.display(), what.join(", "));
    }
}

/// Reads an EXR: colour (R, G, B or Y; A or 1) and every other channel as layers.
pub fn read_exr(path: impl AsRef<Path>) -> Result<Rendered, ImageError> {
    let path = path.as_ref();
    let image = x::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .all_layers()
        .all_attributes()
        .from_file(path)
        .map_err(|source| ImageError::Exr {
            path: path.to_path_buf(),
            action: "decoding",
            source,
        })?;
    let mut size = None;
    let mut channels: BTreeMap<String, Vec<f32>> = BTreeMap::new();
    for (index, part) in image.layer_data.iter().enumerate() {
        let part_size = (part.size.0, part.size.1);
        if *size.get_or_insert(part_size) != part_size {
            return Err(ImageError::Layer {
                path: path.to_path_buf(),
                layer: part
                    .attributes
                    .layer_name
                    .as_ref()
                    .map(|t| t.to_string())
                    .unwrap_or_default(),
                reason: format!(
                    "parts differ in size ({}x{} vs {}x{})",
                    part_size.0,
                    part_size.1,
                    size.unwrap().0,
                    size.unwrap().1
                ),
            });
        }
        let prefix = match &part.attributes.layer_name {
            Some(name) if index > 0 && !name.as_slice().is_empty() => format!("{name}."),
            _ => String::new(),
        };
        for channel in &part.channel_data.list {
            let name = format!("{prefix}{}", channel.name);
            channels.insert(name, channel.sample_data.values_as_f32().collect());
        }
    }
    let (width, height) = size.unwrap_or((0, 0));
    let missing = |channel: &str| ImageError::MissingChannel {
        path: path.to_path_buf(),
        channel: channel.to_string(),
    };
    let (r, g, b) = match (
        channels.remove("R"),
        channels.remove("G"),
        channels.remove("B"),
    ) {
        (Some(r), Some(g), Some(b)) => (r, g, b),
        (None, None, None) => {
            let y = channels.remove("Y").ok_or_else(|| missing("R"))?;
            (y.clone(), y.clone(), y)
        }
        (r, g, _) => {
            return Err(missing(if r.is_none() {
                "R"
            } else if g.is_none() {
                "G"
            } else {
                "B"
            }));
        }
    };
    let a = channels.remove("A");
    let pixels = (0..r.len())
        .map(|i| Vec4::new(r[i], g[i], b[i], a.as_ref().map_or(1.0, |a| a[i])))
        .collect();
    let color = Image {
        width: width as u32,
        height: height as u32,
        pixels,
    };
    Ok(Rendered {
        color,
        layers: group_layers(channels),
    })
}

/// Groups `layer.channel` names into layers with interleaved data.
fn group_layers(channels: BTreeMap<String, Vec<f32>>) -> Vec<Layer> {
    let mut grouped: BTreeMap<String, Vec<(String, Vec<f32>)>> = BTreeMap::new();
    for (full, values) in channels {
        let (layer, channel) = match full.rsplit_once('.') {
            Some((layer, channel)) => (layer.to_string(), channel.to_string()),
            None => (full.clone(), full),
        };
        grouped.entry(layer).or_default().push((channel, values));
    }
    grouped
        .into_iter()
        .map(|(name, mut list)| {
            list.sort_by(|a, b| channel_rank(&a.0).cmp(&channel_rank(&b.0)));
            let pixels = list[0].1.len();
            let mut data = Vec::with_capacity(pixels * list.len());
            for i in 0..pixels {
                data.extend(list.iter().map(|(_, v)| v[i]));
            }
            Layer {
                name,
                channels: list.into_iter().map(|(c, _)| c).collect(),
                data,
            }
        })
        .collect()
}

/// R, G, B, A, X, Y, Z, W first, then the rest alphabetically.
fn channel_rank(name: &str) -> (usize, &str) {
    let known = ["R", "G", "B", "A", "X", "Y", "Z", "W"];
    (
        known.iter().position(|k| *k == name).unwrap_or(known.len()),
        name,
    )
}

#[cfg(test)]
#[path = "exr_tests.rs"]
mod tests;
