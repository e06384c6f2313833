//! `report.html`: one self-contained page (nothing from the network) built from the askama
//! template `templates/report.html` with its stylesheet `report.css` and script `report.js`.
//!
//! The renders (local, global, their parts, the fitted image) are embedded as linear `f32` RGB
//! and drawn by the script on canvases through the display the reader picks (linear as OpenGL,
//! sRGB, or an exposure with a tone map), the same formula as [`DisplayTransform::apply`]. The
//! error maps and the shadow mask are embedded PNGs (they are already display values) with
//! HTML/CSS colour bars. The script also gives zoom, a pixel probe (local, global and their
//! difference under the pointer), an A/B key toggle and a before/after slider.
//!
//! When every image has decoded and every canvas is drawn, the page sets its title to `ok` (an
//! error sets it to `error: ...`) and `data-decoded` / `data-drawn` on `<body>` to the counts,
//! which a headless browser test reads back.

use askama::Template;
use glam::Vec4;

use super::colorbar::{
    css_gradient, difference_color, difference_ticks, flip_ticks, format_number, magma,
};
use super::summary::{MetricsSummary, Summary};
use super::{CompareError, Comparison};
use crate::image::metrics::PerChannel;
use crate::image::{DisplayTransform, Encoding, Image, Tonemap};

/// How [`Comparison::write_with`] shows the renders and what the report says about the run.
#[derive(Debug, Clone, Default)]
pub struct WriteOptions {
    /// The display transform of the render PNGs (local, global, their parts, the fitted
    /// image) and the report's initial display. The default is classic OpenGL's (linear,
    /// clamped), in which `local.png` compares with OpenGL directly. Error maps and the shadow
    /// mask are always written with the default.
    pub display: DisplayTransform,
    /// The command line that made the comparison, shown in the report's "reproduce" block.
    pub command_line: Option<String>,
}

/// RFC 4648 base64 with padding, for `data:` URIs and the embedded pixels.
pub fn base64(bytes: &[u8]) -> String {
    use base64::Engine;
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

/// The image's RGB as little-endian `f32`, base64: what `report.js` decodes.
fn pixels_b64(image: &Image) -> String {
    let bytes: Vec<u8> = image
        .pixels
        .iter()
        .flat_map(|p| p.truncate().to_array())
        .flat_map(f32::to_le_bytes)
        .collect();
    base64(&bytes)
}

/// An 8-bit PNG of display values (the default transform), as a `data:` URI.
fn png_uri(image: &Image) -> Result<String, CompareError> {
    use ::image::ImageEncoder;
    let d = DisplayTransform::default();
    let rgb: Vec<u8> = image
        .pixels
        .iter()
        .flat_map(|p| d.apply(p.truncate()).to_array())
        .map(|v| (v * 255.0).round() as u8)
        .collect();
    let mut out = Vec::new();
    ::image::codecs::png::PngEncoder::new(&mut out)
        .write_image(
            &rgb,
            image.width,
            image.height,
            ::image::ExtendedColorType::Rgb8,
        )
        .map_err(|e| CompareError::Io {
            path: "report.html".into(),
            action: "encode an embedded PNG",
            source: std::io::Error::other(e),
        })?;
    Ok(format!("data:image/png;base64,{}", base64(&out)))
}

fn num(v: f64) -> String {
    if v.is_nan() {
        "–".into()
    } else if v.is_infinite() {
        "∞".into()
    } else if v != 0.0 && v.abs() < 1e-3 {
        format!("{v:.3e}")
    } else {
        format!("{v:.4}")
    }
}

/// A word the shell leaves alone, or the word in single quotes.
fn shell_word(w: &str) -> String {
    let plain = !w.is_empty()
        && w.chars()
            .all(|c| c.is_ascii_alphanumeric() || "_-./=:,+@%".contains(c));
    if plain {
        w.to_string()
    } else {
        format!("'{}'", w.replace('\'', "'\\''"))
    }
}

/// The command line of this process, quoted for a POSIX shell.
pub fn current_command_line() -> String {
    std::env::args()
        .map(|a| shell_word(&a))
        .collect::<Vec<_>>()
        .join(" ")
}

struct Row {
    name: String,
    cells: Vec<String>,
}

struct Table {
    head: String,
    rows: Vec<Row>,
    flip: String,
}

fn metrics_table(m: &MetricsSummary) -> Table {
    let row = |name: String, p: &PerChannel| Row {
        name,
        cells: [p.r, p.g, p.b, p.all].map(num).to_vec(),
    };
    Table {
        head: format!("{} vs {}", m.test, m.reference),
        rows: vec![
            row("RMSE".into(), &m.rmse),
            row("relative MSE".into(), &m.relative_mse),
            row("PSNR (dB)".into(), &m.psnr),
            row("SSIM".into(), &m.ssim),
            row(format!("mean {} (all: luminance)", m.test), &m.mean_test),
            row(
                format!("mean {} (all: luminance)", m.reference),
                &m.mean_reference,
            ),
        ],
        flip: [m.flip_mean, m.flip_p50, m.flip_p90, m.flip_p99]
            .map(num)
            .join(" / "),
    }
}

/// A tick of an HTML colour bar: position in % and which end it is aligned to.
struct Label {
    pos: f64,
    align: &'static str,
    text: String,
}

struct Bar {
    gradient: String,
    labels: Vec<Label>,
}

fn bar(colormap: impl Fn(f64) -> Vec4, ticks: &[super::Tick]) -> Bar {
    Bar {
        gradient: css_gradient(colormap),
        labels: ticks
            .iter()
            .map(|t| Label {
                pos: 100.0 * t.at,
                align: if t.at <= 0.0 {
                    "first"
                } else if t.at >= 1.0 {
                    "last"
                } else {
                    ""
                },
                text: t.label.clone(),
            })
            .collect(),
    }
}

struct Bin {
    height: f64,
    title: String,
}

/// A part of a model's mean luminance, as a share of the longest bar.
struct Segment {
    class: &'static str,
    width: f64,
    title: String,
}

struct PartsBar {
    name: &'static str,
    segments: Vec<Segment>,
    text: String,
}

/// A render drawn by the script from embedded linear pixels.
struct Render {
    key: &'static str,
    pixels: String,
}

#[derive(Template)]
#[template(path = "report.html", escape = "html")]
struct Page<'a> {
    s: &'a Summary,
    style: &'static str,
    script: &'static str,
    config: String,
    intro: String,
    renders: Vec<Render>,
    difference: String,
    difference_bar: Bar,
    difference_caption: String,
    flip: String,
    flip_bar: Bar,
    histogram: Vec<Bin>,
    tables: Vec<Table>,
    reference_file: Option<String>,
    fit: Vec<Row>,
    fit_pixels: usize,
    fit_reduction: String,
    parts: Vec<PartsBar>,
    shadow: Option<(String, String)>,
    command_line: String,
    version: &'static str,
    seed: u64,
    date: String,
}

const STYLE: &str = include_str!("../../templates/report.css");
const SCRIPT: &str = include_str!("../../templates/report.js");

/// JSON inside `<script>`: `</` would end the element early.
fn script_json(v: &serde_json::Value) -> String {
    v.to_string().replace("</", "<\\/")
}

fn histogram(c: &Comparison) -> Vec<Bin> {
    let mut bins = [0usize; 20];
    for p in &c.flip.map.pixels {
        bins[((p.x.clamp(0.0, 1.0) * 20.0) as usize).min(19)] += 1;
    }
    let n = c.flip.map.pixels.len().max(1) as f64;
    let max = bins.iter().copied().max().unwrap_or(1).max(1) as f64;
    bins.iter()
        .enumerate()
        .map(|(i, &b)| Bin {
            height: 100.0 * b as f64 / max,
            title: format!(
                "FLIP {:.2}–{:.2}: {:.1} % of pixels",
                i as f64 / 20.0,
                (i + 1) as f64 / 20.0,
                100.0 * b as f64 / n
            ),
        })
        .collect()
}

fn parts(s: &Summary) -> Vec<PartsBar> {
    let p = &s.parts;
    let bars = [
        ("local", p.local_direct, p.local_ambient, "ambient"),
        ("global", p.global_direct, p.global_indirect, "indirect"),
    ];
    let max = bars
        .iter()
        .map(|b| b.1.max(0.0) + b.2.max(0.0))
        .fold(1e-9, f64::max);
    bars.iter()
        .map(|&(name, direct, extra, extra_name)| PartsBar {
            name,
            segments: vec![
                Segment {
                    class: "direct",
                    width: 100.0 * direct.max(0.0) / max,
                    title: format!("direct {}", num(direct)),
                },
                Segment {
                    class: extra_name,
                    width: 100.0 * extra.max(0.0) / max,
                    title: format!("{extra_name} {}", num(extra)),
                },
            ],
            text: format!("{} direct + {} {extra_name}", num(direct), num(extra)),
        })
        .collect()
}

fn display_json(d: &DisplayTransform) -> serde_json::Value {
    serde_json::json!({
        "exposure": d.exposure,
        "tonemap": match d.tonemap {
            Tonemap::Clamp => "clamp",
            Tonemap::Reinhard => "reinhard",
            Tonemap::Aces => "aces",
        },
        "encoding": match d.encoding {
            Encoding::Linear => "linear",
            Encoding::Srgb => "srgb",
        },
    })
}

/// The page for `c` (with its summary `s`).
pub fn html(c: &Comparison, s: &Summary, options: &WriteOptions) -> Result<String, CompareError> {
    let renders = [
        ("local", &c.local.clamped),
        ("local-hdr", &c.local.hdr),
        ("global", &c.global.color),
        ("local-fitted", &c.fitted),
        ("local-direct", &c.local.direct),
        ("local-ambient", &c.local.ambient),
        ("global-direct", &c.global_direct),
        ("global-indirect", &c.global_indirect),
    ]
    .into_iter()
    .map(|(key, image)| Render {
        key,
        pixels: pixels_b64(image),
    })
    .collect();
    let config = serde_json::json!({
        "width": s.width,
        "height": s.height,
        "display": display_json(&options.display),
    });
    let intro = format!(
        "{}×{} pixels. Local: OpenGL fixed-function lighting, {:?} shading, {} s. Global: path \
         tracer, {}, max depth {}, {} s (stopped: {}).",
        s.width,
        s.height,
        s.local.shading,
        num(s.local.time_s),
        crate::trace::spp_words(s.global.spp_min, s.global.spp_mean, s.global.spp_max),
        s.global.max_depth,
        num(s.global.time_s),
        s.global.stop,
    );
    let mut tables = vec![metrics_table(&s.local_vs_global)];
    if let Some(r) = &s.reference {
        tables.push(metrics_table(&r.local));
        tables.push(metrics_table(&r.global));
    }
    let f = &s.ambient_fit;
    let g = |v: Option<f64>| v.map_or("– (no pixel depends on it)".to_string(), num);
    let a = s.local.scene_ambient;
    let fit = vec![
        Row {
            name: "scene's global ambient".into(),
            cells: vec![
                num(a[0] as f64),
                num(a[1] as f64),
                num(a[2] as f64),
                "".into(),
            ],
        },
        Row {
            name: "fitted global ambient".into(),
            cells: vec![g(f.ambient[0]), g(f.ambient[1]), g(f.ambient[2]), "".into()],
        },
        Row {
            name: "RMSE before".into(),
            cells: [
                f.rmse_before.r,
                f.rmse_before.g,
                f.rmse_before.b,
                f.rmse_before.all,
            ]
            .map(num)
            .to_vec(),
        },
        Row {
            name: "RMSE after".into(),
            cells: [
                f.rmse_after.r,
                f.rmse_after.g,
                f.rmse_after.b,
                f.rmse_after.all,
            ]
            .map(num)
            .to_vec(),
        },
    ];
    let shadow = if c.shadow.lights == 0 {
        None
    } else {
        Some((
            png_uri(&c.shadow.image)?,
            format!(
                "White: a light the local model uses is blocked from the visible point ({} of {} \
                 surface pixels, {} %). The local model lights these pixels anyway.",
                s.shadow.shadowed_pixels,
                s.shadow.surface_pixels,
                num(100.0 * s.shadow.shadowed_fraction)
            ),
        ))
    };
    let page = Page {
        s,
        style: STYLE,
        script: SCRIPT,
        config: script_json(&config),
        intro,
        renders,
        difference: png_uri(&c.difference)?,
        difference_bar: bar(difference_color, &difference_ticks(c.difference_scale)),
        difference_caption: format!(
            "Signed luminance difference local − global: red where local is brighter, blue \
             where darker, full colour at ±{} (the 99th percentile of |difference|).",
            format_number(c.difference_scale)
        ),
        flip: png_uri(&crate::image::metrics::flip_heatmap(&c.flip.map))?,
        flip_bar: bar(magma, &flip_ticks()),
        histogram: histogram(c),
        tables,
        reference_file: s.reference.as_ref().map(|r| r.file.clone()),
        fit,
        fit_pixels: f.pixels,
        fit_reduction: format!("{:.1}", 100.0 * f.mse_reduction),
        parts: parts(s),
        shadow,
        command_line: options
            .command_line
            .clone()
            .unwrap_or_else(|| "(made through the library, not the command line)".into()),
        version: env!("CARGO_PKG_VERSION"),
        seed: c.seed,
        date: humantime::format_rfc3339_seconds(std::time::SystemTime::now()).to_string(),
    };
    page.render().map_err(|e| CompareError::Io {
        path: "report.html".into(),
        action: "fill in the report template",
        source: std::io::Error::other(e),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc_4648_vectors() {
        for (i, o) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(i.as_bytes()), o);
        }
    }

    #[test]
    fn shell_words_are_quoted_only_when_needed() {
        assert_eq!(shell_word("--spp"), "--spp");
        assert_eq!(shell_word("scenes/cbox.toml"), "scenes/cbox.toml");
        assert_eq!(shell_word("my scene.toml"), "'my scene.toml'");
        assert_eq!(shell_word("it's"), "'it'\\''s'");
        assert_eq!(shell_word(""), "''");
    }

    #[test]
    fn json_in_a_script_cannot_close_it() {
        let v = serde_json::json!({ "name": "</script><b>" });
        assert!(!script_json(&v).contains("</"));
    }
}
