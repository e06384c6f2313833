//! `report.html`: one self-contained page (PNGs embedded as `data:` URIs, inline CSS, SVG and a
//! few lines of plain JavaScript; nothing from the network) showing both images side by side, a
//! before/after slider, the difference and FLIP maps with their scales, the parts of each
//! model, the shadow mask, the metrics tables, the fitted ambient and two small plots.
//!
//! When every image has decoded, the page sets its title to `ok` (an error sets it to
//! `error: ...`) and `data-decoded` on `<body>` to the number of decoded images, which a
//! headless browser test reads back.

use std::fmt::Write;
use std::path::Path;

use super::font::format_number;
use super::summary::{MetricsSummary, Summary};
use super::{CompareError, Comparison};
use crate::image::metrics::PerChannel;

const STYLE: &str = "
body{font-family:system-ui,sans-serif;margin:1.5em;background:#1b1b1b;color:#ddd;max-width:72em}
h1,h2{font-weight:600}h2{margin-top:1.6em;border-bottom:1px solid #444}
.row{display:flex;flex-wrap:wrap;gap:1em}
figure{margin:0}figcaption{font-size:.85em;color:#aaa;max-width:24em}
img{image-rendering:pixelated;width:24em;max-width:100%;display:block}
.slider{position:relative;width:32em;max-width:100%}
.slider img{width:100%}.slider img.top{position:absolute;left:0;top:0}
input[type=range]{width:32em;max-width:100%}
table{border-collapse:collapse;margin:.5em 0}td,th{padding:.2em .7em;text-align:right;border-bottom:1px solid #333}
th:first-child,td:first-child{text-align:left}
svg text{fill:#ccc;font-size:11px}
";

const SCRIPT: &str = "
window.addEventListener('error', function (e) { document.title = 'error: ' + e.message; });
var pos = document.getElementById('pos'), cut = document.getElementById('before');
function slide() { cut.style.clipPath = 'inset(0 ' + (100 - pos.value) + '% 0 0)'; }
pos.addEventListener('input', slide);
slide();
window.addEventListener('load', function () {
  var bad = Array.prototype.filter.call(document.images, function (i) {
    return !(i.complete && i.naturalWidth > 0);
  });
  document.body.setAttribute('data-decoded', document.images.length - bad.length);
  if (document.title.indexOf('error') !== 0) {
    document.title = bad.length === 0 ? 'ok' : 'broken images: ' + bad.length;
  }
});
";

/// RFC 4648 base64 with padding, for `data:` URIs.
pub fn base64(bytes: &[u8]) -> String {
    use base64::Engine;
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

/// Escapes text for HTML element content and attribute values.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn data_uri(dir: &Path, name: &str) -> Result<String, CompareError> {
    let path = dir.join(name);
    let bytes = std::fs::read(&path).map_err(|source| CompareError::Io {
        path,
        action: "read back for the report",
        source,
    })?;
    Ok(format!("data:image/png;base64,{}", base64(&bytes)))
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

fn metrics_table(m: &MetricsSummary) -> String {
    let mut t = format!(
        "<table><tr><th>{} vs {}</th><th>R</th><th>G</th><th>B</th><th>all</th></tr>",
        escape(&m.test),
        escape(&m.reference)
    );
    let mut row = |name: &str, p: &PerChannel| {
        let _ = write!(
            t,
            "<tr><td>{name}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            num(p.r),
            num(p.g),
            num(p.b),
            num(p.all)
        );
    };
    row("RMSE", &m.rmse);
    row("relative MSE", &m.relative_mse);
    row("PSNR (dB)", &m.psnr);
    row("SSIM", &m.ssim);
    row(
        &format!("mean {} (all: luminance)", escape(&m.test)),
        &m.mean_test,
    );
    row(
        &format!("mean {} (all: luminance)", escape(&m.reference)),
        &m.mean_reference,
    );
    let _ = write!(
        t,
        "<tr><td>FLIP mean / p50 / p90 / p99</td><td colspan=4>{} / {} / {} / {}</td></tr></table>",
        num(m.flip_mean),
        num(m.flip_p50),
        num(m.flip_p90),
        num(m.flip_p99)
    );
    t
}

/// A histogram of the FLIP errors in 20 bins, as inline SVG.
fn flip_histogram(c: &Comparison) -> String {
    let mut bins = [0usize; 20];
    for p in &c.flip.map.pixels {
        bins[((p.x.clamp(0.0, 1.0) * 20.0) as usize).min(19)] += 1;
    }
    let n = c.flip.map.pixels.len().max(1) as f64;
    let max = bins.iter().copied().max().unwrap_or(1).max(1) as f64;
    let mut svg = String::from(
        "<svg width=\"420\" height=\"170\" viewBox=\"0 0 420 170\" role=\"img\">\
         <title>FLIP error histogram</title>",
    );
    for (i, &b) in bins.iter().enumerate() {
        let h = 130.0 * b as f64 / max;
        let _ = write!(
            svg,
            "<rect x=\"{}\" y=\"{:.1}\" width=\"18\" height=\"{:.1}\" fill=\"#e8765a\">\
             <title>{:.2}–{:.2}: {:.1} %</title></rect>",
            10 + i * 20,
            140.0 - h,
            h,
            i as f64 / 20.0,
            (i + 1) as f64 / 20.0,
            100.0 * b as f64 / n
        );
    }
    for t in [0.0, 0.25, 0.5, 0.75, 1.0] {
        let _ = write!(
            svg,
            "<text x=\"{:.0}\" y=\"156\" text-anchor=\"middle\">{}</text>",
            10.0 + 400.0 * t,
            format_number(t)
        );
    }
    svg.push_str("<text x=\"210\" y=\"169\" text-anchor=\"middle\">FLIP error (share of pixels per bin)</text></svg>");
    svg
}

/// Mean luminance of each model split into its parts, as stacked bars.
fn parts_chart(s: &Summary) -> String {
    let p = &s.parts;
    let bars = [
        ("local", p.local_direct, p.local_ambient, "ambient"),
        ("global", p.global_direct, p.global_indirect, "indirect"),
    ];
    let max = bars
        .iter()
        .map(|b| b.1.max(0.0) + b.2.max(0.0))
        .fold(1e-9, f64::max);
    let mut svg = String::from(
        "<svg width=\"640\" height=\"110\" viewBox=\"0 0 640 110\" role=\"img\">\
         <title>Mean luminance by part</title>",
    );
    for (i, (name, direct, extra, extra_name)) in bars.iter().enumerate() {
        let y = 10 + i * 45;
        let wd = 300.0 * direct.max(0.0) / max;
        let we = 300.0 * extra.max(0.0) / max;
        let _ = write!(
            svg,
            "<text x=\"0\" y=\"{}\">{name}</text>\
             <rect x=\"50\" y=\"{y}\" width=\"{wd:.1}\" height=\"28\" fill=\"#6a9fd8\"><title>direct {}</title></rect>\
             <rect x=\"{:.1}\" y=\"{y}\" width=\"{we:.1}\" height=\"28\" fill=\"#e8b75a\"><title>{extra_name} {}</title></rect>\
             <text x=\"{:.1}\" y=\"{}\">{} + {} {extra_name}</text>",
            y + 18,
            num(*direct),
            50.0 + wd,
            num(*extra),
            55.0 + wd + we,
            y + 18,
            num(*direct),
            num(*extra),
        );
    }
    svg.push_str("</svg>");
    svg
}

fn figure(uri: &str, alt: &str, caption: &str) -> String {
    format!(
        "<figure><img src=\"{uri}\" alt=\"{}\"><figcaption>{caption}</figcaption></figure>",
        escape(alt)
    )
}

/// The page, reading the PNGs [`Comparison::write`] has already put into `dir`.
pub fn html(c: &Comparison, s: &Summary, dir: &Path) -> Result<String, CompareError> {
    let img = |name: &str| data_uri(dir, name);
    let local = img("local.png")?;
    let global = img("global.png")?;
    let name = escape(&s.scene);
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">\
         <title>illum compare: {name}</title><style>{STYLE}</style></head><body>\
         <h1>{name}: local against global</h1>\
         <p>{}×{} pixels. Local: OpenGL fixed-function lighting, {:?} shading, {} s. \
         Global: path tracer, {:.1} spp, max depth {}, {} s (stopped by {}).</p>",
        s.width,
        s.height,
        s.local.shading,
        num(s.local.time_s),
        s.global.spp_mean,
        s.global.max_depth,
        num(s.global.time_s),
        escape(&s.global.stop),
    );
    h.push_str("<h2>Both renders</h2><div class=\"row\">");
    h.push_str(&figure(
        &local,
        "local render",
        "Local (as OpenGL shows it: clamped)",
    ));
    h.push_str(&figure(&global, "global render", "Global (path traced)"));
    let _ = write!(
        h,
        "</div><h2>Before / after</h2><div class=\"slider\">\
         <img src=\"{global}\" alt=\"global\"><img id=\"before\" class=\"top\" src=\"{local}\" alt=\"local\"></div>\
         <input id=\"pos\" type=\"range\" min=\"0\" max=\"100\" value=\"50\" aria-label=\"local | global\">\
         <p>Left of the cut: local; right: global.</p>"
    );
    h.push_str("<h2>Where they differ</h2><div class=\"row\">");
    h.push_str(&figure(
        &img("difference.png")?,
        "signed difference",
        &format!(
            "Signed luminance difference local − global: red where local is brighter, blue \
             where darker, full colour at ±{}.",
            num(s.difference_scale)
        ),
    ));
    h.push_str(&figure(
        &img("flip.png")?,
        "FLIP error map",
        "FLIP error (0 = no visible difference, 1 = maximal), magma colour map.",
    ));
    h.push_str("</div><h2>Metrics</h2>");
    h.push_str(&metrics_table(&s.local_vs_global));
    h.push_str(
        "<p>On linear values: the unclamped local image (local.exr) against the global one. \
         FLIP sees both as a display does (clamped, 8-bit).</p>",
    );
    if let Some(r) = &s.reference {
        let _ = write!(h, "<h3>Against {}</h3>", escape(&r.file));
        h.push_str(&metrics_table(&r.local));
        h.push_str(&metrics_table(&r.global));
    }
    h.push_str(&flip_histogram(c));

    let f = &s.ambient_fit;
    let g = |v: Option<f64>| v.map_or("– (no pixel depends on it)".to_string(), num);
    let _ = write!(
        h,
        "<h2>Fitted ambient</h2><p>The constant global ambient that brings the local image \
         closest to the global one (least squares over the {} pixels that show an ambient \
         material; unclamped renders): how good is “ambient = constant” as a stand-in for \
         global illumination here?</p><table>\
         <tr><th></th><th>R</th><th>G</th><th>B</th><th>all</th></tr>\
         <tr><td>scene's global ambient</td><td>{}</td><td>{}</td><td>{}</td><td></td></tr>\
         <tr><td>fitted global ambient</td><td>{}</td><td>{}</td><td>{}</td><td></td></tr>\
         <tr><td>RMSE before</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\
         <tr><td>RMSE after</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr></table>\
         <p>The fit removes {:.1} % of the squared error.</p>",
        f.pixels,
        num(s.local.scene_ambient[0] as f64),
        num(s.local.scene_ambient[1] as f64),
        num(s.local.scene_ambient[2] as f64),
        g(f.ambient[0]),
        g(f.ambient[1]),
        g(f.ambient[2]),
        num(f.rmse_before.r),
        num(f.rmse_before.g),
        num(f.rmse_before.b),
        num(f.rmse_before.all),
        num(f.rmse_after.r),
        num(f.rmse_after.g),
        num(f.rmse_after.b),
        num(f.rmse_after.all),
        100.0 * f.mse_reduction,
    );
    h.push_str("<div class=\"row\">");
    h.push_str(&figure(
        &img("local-fitted.png")?,
        "local with fitted ambient",
        "Local with the fitted ambient.",
    ));
    h.push_str(&figure(&global, "global render", "Global, for comparison."));
    h.push_str("</div><h2>Parts of each model</h2><div class=\"row\">");
    for (file, caption) in [
        ("local-direct.png", "Local diffuse + specular (+ emission)"),
        ("local-ambient.png", "Local ambient terms"),
        ("global-direct.png", "Global direct light (first bounce)"),
        ("global-indirect.png", "Global indirect light"),
    ] {
        h.push_str(&figure(&img(file)?, caption, caption));
    }
    h.push_str("</div>");
    h.push_str(&parts_chart(s));
    let _ = write!(
        h,
        "<h2>Shadows</h2><div class=\"row\">{}</div>",
        figure(
            &img("shadow-mask.png")?,
            "shadow mask",
            &format!(
                "White: a light the local model uses is blocked from the visible point ({} of {} \
                 surface pixels, {} %). The local model lights these pixels anyway.",
                s.shadow.shadowed_pixels,
                s.shadow.surface_pixels,
                num(100.0 * s.shadow.shadowed_fraction)
            ),
        )
    );
    let _ = write!(h, "<script>{SCRIPT}</script></body></html>");
    Ok(h)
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
        assert_eq!(
            escape("<a href=\"x\">&</a>"),
            "&lt;a href=&quot;x&quot;&gt;&amp;&lt;/a&gt;"
        );
    }
}
