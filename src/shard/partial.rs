//! The partial EXR a shard writes: one part, `width × rows` pixels (its tile), and for each
//! canonical piece `p` of its sample range 32 channels of u32 words named `pNN.FIELD`, which
//! hold the piece's [`Sums`] bit for bit: f64 sums as `.hi`/`.lo` halves of their bits, f32
//! sums as their bits, counts as they are. The header's `illumPartial*` text attributes hold
//! the [`ShardHeader`] (numbers in decimal, f32 values as the hex of their bits).

use std::collections::HashMap;
use std::path::Path;

use ::exr::meta::attribute::{AttributeValue, Text};
use ::exr::prelude as x;
use ::exr::prelude::{ReadChannels, ReadLayers, WritableImage};
use glam::Vec3;

use super::{ShardError, ShardHeader};
use crate::image::{ImageError, write_atomic};
use crate::trace::{ShardOutput, Span, Sums, canonical_spans};

/// Words per piece, and their channel names (EXR sorts channels; names find them back).
const WORDS: usize = 32;
const FIELDS: [&str; WORDS] = [
    "sumR.hi",
    "sumR.lo",
    "sumG.hi",
    "sumG.lo",
    "sumB.hi",
    "sumB.lo",
    "lumSq.hi",
    "lumSq.lo",
    "sqR.hi",
    "sqR.lo",
    "sqG.hi",
    "sqG.lo",
    "sqB.hi",
    "sqB.lo",
    "directR.hi",
    "directR.lo",
    "directG.hi",
    "directG.lo",
    "directB.hi",
    "directB.lo",
    "albedoR",
    "albedoG",
    "albedoB",
    "normalX",
    "normalY",
    "normalZ",
    "positionX",
    "positionY",
    "positionZ",
    "depth",
    "count",
    "hits",
];

fn to_words(s: &Sums) -> [u32; WORDS] {
    let mut w = [0u32; WORDS];
    let f64s = [
        s.sum[0],
        s.sum[1],
        s.sum[2],
        s.lum_sq,
        s.sum_sq[0],
        s.sum_sq[1],
        s.sum_sq[2],
        s.direct[0],
        s.direct[1],
        s.direct[2],
    ];
    for (i, v) in f64s.iter().enumerate() {
        let b = v.to_bits();
        w[2 * i] = (b >> 32) as u32;
        w[2 * i + 1] = b as u32;
    }
    let f32s = [
        s.albedo.to_array(),
        s.normal.to_array(),
        s.position.to_array(),
    ]
    .concat();
    for (i, v) in f32s.iter().chain([&s.depth]).enumerate() {
        w[20 + i] = v.to_bits();
    }
    w[30] = s.count;
    w[31] = s.hits;
    w
}

fn from_words(w: &[u32; WORDS]) -> Sums {
    let d = |i: usize| f64::from_bits(((w[2 * i] as u64) << 32) | w[2 * i + 1] as u64);
    let f = |i: usize| f32::from_bits(w[20 + i]);
    let v3 = |i: usize| Vec3::new(f(i), f(i + 1), f(i + 2));
    Sums {
        sum: [d(0), d(1), d(2)],
        lum_sq: d(3),
        sum_sq: [d(4), d(5), d(6)],
        direct: [d(7), d(8), d(9)],
        albedo: v3(0),
        normal: v3(3),
        position: v3(6),
        depth: f(9),
        count: w[30],
        hits: w[31],
    }
}

fn hex_f32s(v: &[f32]) -> String {
    v.iter()
        .map(|f| format!("{:08x}", f.to_bits()))
        .collect::<Vec<_>>()
        .join(",")
}

fn header_fields(h: &ShardHeader) -> Vec<(&'static str, String)> {
    vec![
        ("illumPartial", "1".into()),
        ("illumPartialSceneHash", format!("{:016x}", h.scene_hash)),
        ("illumPartialScene", h.scene_name.clone()),
        ("illumPartialSeed", h.seed.to_string()),
        ("illumPartialSize", format!("{}x{}", h.width, h.height)),
        ("illumPartialSettings", h.settings.clone()),
        ("illumPartialSpp", h.spp.to_string()),
        (
            "illumPartialSamples",
            format!("{}..{}", h.samples.0, h.samples.1),
        ),
        ("illumPartialTile", format!("{}/{}", h.tile.0, h.tile.1)),
        ("illumPartialAlphaMiss", hex_f32s(&[h.alpha_miss])),
        ("illumPartialView", hex_f32s(&h.view)),
        ("illumPartialProjection", hex_f32s(&h.projection)),
        ("illumPartialSeconds", h.seconds.to_string()),
    ]
}

/// Writes a shard's output to `path`, atomically.
pub fn write_partial(path: &Path, h: &ShardHeader, out: &ShardOutput) -> Result<(), ShardError> {
    let (r0, r1) = h.rows();
    let size = (h.width as usize, (r1 - r0) as usize);
    let p = out.spans.len();
    let mut channels = Vec::with_capacity(p * WORDS);
    let mut words: Vec<Vec<u32>> = vec![Vec::with_capacity(size.0 * size.1); p * WORDS];
    for (i, s) in out.sums.iter().enumerate() {
        let piece = i % p;
        for (k, w) in to_words(s).into_iter().enumerate() {
            words[piece * WORDS + k].push(w);
        }
    }
    for (c, data) in words.into_iter().enumerate() {
        let name = format!("p{:02}.{}", c / WORDS, FIELDS[c % WORDS]);
        channels.push(x::AnyChannel::new(
            Text::from_slice_unchecked(name.as_bytes()),
            x::FlatSamples::U32(data),
        ));
    }
    let mut attributes = x::LayerAttributes::default();
    for (name, value) in header_fields(h) {
        attributes.other.insert(
            Text::from_slice_unchecked(name.as_bytes()),
            AttributeValue::Text(Text::from_slice_unchecked(value.as_bytes())),
        );
    }
    let layer = x::Layer::new(
        size,
        attributes,
        x::Encoding::SMALL_LOSSLESS,
        x::AnyChannels::sort(channels.into()),
    );
    write_atomic(path, |writer| {
        x::Image::from_layer(layer)
            .write()
            .to_buffered(writer)
            .map_err(|source| ImageError::Exr {
                path: path.to_path_buf(),
                action: "encoding",
                source,
            })
    })?;
    Ok(())
}

/// A partial read back: its header, spans and `spans.len()` sums per pixel.
pub struct Partial {
    pub header: ShardHeader,
    pub spans: Vec<Span>,
    pub sums: Vec<Sums>,
}

/// Reads a partial EXR, refusing a file that is not one (naming the file and the field).
pub fn read_partial(path: &Path) -> Result<Partial, ShardError> {
    let bad = |message: String| ShardError::Part {
        path: path.to_path_buf(),
        message,
    };
    let image = x::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .map_err(|source| ImageError::Exr {
            path: path.to_path_buf(),
            action: "decoding",
            source,
        })?;
    let layer = image.layer_data;
    let attr = |name: &str| match layer
        .attributes
        .other
        .get(&Text::from_slice_unchecked(name.as_bytes()))
    {
        Some(AttributeValue::Text(t)) => Ok(String::from_utf8_lossy(t.as_slice()).into_owned()),
        _ => Err(bad(format!(
            "not a partial render of illum: no `{name}` attribute (write one with \
             `illum render --samples A..B` or `--tile I/N`)"
        ))),
    };
    attr("illumPartial")?;
    let field = |name: &str, what: &str| bad(format!("attribute `{name}`: not {what}"));
    let pair = |name: &str, sep: &str| -> Result<(u32, u32), ShardError> {
        let text = attr(name)?;
        text.split_once(sep)
            .and_then(|(a, b)| Some((a.parse().ok()?, b.parse().ok()?)))
            .ok_or_else(|| field(name, &format!("two numbers A{sep}B")))
    };
    let floats = |name: &str, n: usize| -> Result<Vec<f32>, ShardError> {
        let text = attr(name)?;
        let v: Option<Vec<f32>> = text
            .split(',')
            .map(|h| u32::from_str_radix(h, 16).ok().map(f32::from_bits))
            .collect();
        v.filter(|v| v.len() == n)
            .ok_or_else(|| field(name, &format!("{n} hex f32 values")))
    };
    let number = |name: &str| -> Result<u64, ShardError> {
        attr(name)?
            .parse()
            .map_err(|_| field(name, "a whole number"))
    };
    let size = pair("illumPartialSize", "x")?;
    let samples = pair("illumPartialSamples", "..")?;
    let tile = pair("illumPartialTile", "/")?;
    let header = ShardHeader {
        scene_hash: u64::from_str_radix(&attr("illumPartialSceneHash")?, 16)
            .map_err(|_| field("illumPartialSceneHash", "a hex number"))?,
        scene_name: attr("illumPartialScene")?,
        seed: number("illumPartialSeed")?,
        width: size.0,
        height: size.1,
        settings: attr("illumPartialSettings")?,
        spp: u32::try_from(number("illumPartialSpp")?)
            .map_err(|_| field("illumPartialSpp", "a u32"))?,
        samples,
        tile,
        alpha_miss: floats("illumPartialAlphaMiss", 1)?[0],
        view: floats("illumPartialView", 16)?
            .try_into()
            .unwrap_or([0.0; 16]),
        projection: floats("illumPartialProjection", 16)?
            .try_into()
            .unwrap_or([0.0; 16]),
        seconds: attr("illumPartialSeconds")?
            .parse()
            .map_err(|_| field("illumPartialSeconds", "a number"))?,
    };
    if samples.0 >= samples.1 || samples.1 > header.spp || tile.0 >= tile.1 || tile.1 > size.1 {
        return Err(bad(format!(
            "samples {}..{} of {} spp or tile {}/{} of {} rows is not a part of a render",
            samples.0, samples.1, header.spp, tile.0, tile.1, size.1
        )));
    }
    let (r0, r1) = header.rows();
    if (layer.size.0, layer.size.1) != (size.0 as usize, (r1 - r0) as usize) {
        return Err(bad(format!(
            "{}x{} pixels, but tile {}/{} of a {}x{} image is {}x{}",
            layer.size.0,
            layer.size.1,
            tile.0,
            tile.1,
            size.0,
            size.1,
            size.0,
            r1 - r0
        )));
    }
    let spans = canonical_spans(samples.0, samples.1);
    let by_name: HashMap<String, &x::FlatSamples> = layer
        .channel_data
        .list
        .iter()
        .map(|c| (c.name.to_string(), &c.sample_data))
        .collect();
    let pixels = layer.size.0 * layer.size.1;
    let mut columns = Vec::with_capacity(spans.len() * WORDS);
    for c in 0..spans.len() * WORDS {
        let name = format!("p{:02}.{}", c / WORDS, FIELDS[c % WORDS]);
        match by_name.get(&name) {
            Some(x::FlatSamples::U32(v)) if v.len() == pixels => columns.push(v),
            _ => return Err(bad(format!("channel `{name}` is missing or not u32"))),
        }
    }
    let p = spans.len();
    let columns = &columns;
    let sums = (0..pixels)
        .flat_map(|i| {
            (0..p).map(move |piece| {
                let w: [u32; WORDS] = std::array::from_fn(|k| columns[piece * WORDS + k][i]);
                from_words(&w)
            })
        })
        .collect();
    Ok(Partial {
        header,
        spans,
        sums,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_hold_sums_bit_for_bit() {
        let s = Sums {
            sum: [1.0 / 3.0, -0.0, f64::MAX],
            lum_sq: 1e-300,
            sum_sq: [2.0, 3.0, 4.0],
            direct: [5.0, 6.0, 7.5],
            albedo: Vec3::new(0.1, 0.2, 0.3),
            normal: Vec3::new(-0.0, 1.0, f32::MIN_POSITIVE),
            position: Vec3::new(1e30, -2.0, 3.0),
            depth: 9.25,
            count: 7,
            hits: 5,
        };
        let back = from_words(&to_words(&s));
        assert_eq!(back, s);
        assert_eq!(back.sum[1].to_bits(), (-0.0f64).to_bits());
        assert_eq!(back.normal.x.to_bits(), (-0.0f32).to_bits());
    }
}
