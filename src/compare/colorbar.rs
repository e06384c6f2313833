//! Colour bars under error maps: the colour map as a gradient with tick marks and numbers, so
//! that a picture of the difference or the FLIP error can be read without the report.
//!
//! The bar is appended below the map in the map's own display values (written as PNG with the
//! default options): a gap, the gradient band, ticks under it and the labels under the ticks.
//! Labels are set in the embedded DejaVu Sans through plotters (as `illum bench`'s charts are);
//! the first is aligned to the left edge and the last to the right edge, so none is cut off.
//! The report draws the same bar as HTML/CSS instead (see [`css_gradient`]).

use glam::Vec4;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::image::Image;

const PANEL: Vec4 = Vec4::new(0.12, 0.12, 0.12, 1.0);
const INK: Vec4 = Vec4::ONE;

/// One tick: its place along the bar (0 = left end, 1 = right end) and its label.
#[derive(Debug, Clone, PartialEq)]
pub struct Tick {
    pub at: f64,
    pub label: String,
}

/// The label font's size in pixels for a map `width` pixels wide.
fn font_px(width: u32) -> u32 {
    (width / 22).clamp(10, 18)
}

/// `map` with a bar below it showing `colormap(t)` for `t` from 0 (left) to 1 (right).
pub fn with_colorbar(map: &Image, colormap: impl Fn(f64) -> Vec4, ticks: &[Tick]) -> Image {
    let w = map.width.max(1);
    let scale = (w / 128).max(1);
    let gap = 2 * scale;
    let band = (map.height / 16).max(6 * scale);
    let tick_len = 2 * scale;
    let text = font_px(w) + 4;
    let bar_h = gap + band + tick_len + text;
    let mut out = Image::new(w, map.height + bar_h, PANEL);
    out.pixels[..map.pixels.len()].copy_from_slice(&map.pixels);

    let top = map.height + gap;
    let x_of = |t: f64| ((t.clamp(0.0, 1.0) * (w - 1) as f64).round()) as u32;
    for x in 0..w {
        let c = colormap(if w > 1 {
            x as f64 / (w - 1) as f64
        } else {
            0.0
        });
        for y in top..top + band {
            out.set(x, y, c);
        }
    }
    for tick in ticks {
        let x = x_of(tick.at);
        for y in top + band..top + band + tick_len {
            for dx in 0..scale {
                out.set((x + dx).min(w - 1), y, INK);
            }
        }
    }
    let labels = label_strip(w, text, ticks);
    let y0 = (top + band + tick_len) as usize * w as usize;
    out.pixels[y0..y0 + labels.len()].copy_from_slice(&labels);
    out
}

/// A `w`×`h` strip with each tick's label under its place, in display values.
fn label_strip(w: u32, h: u32, ticks: &[Tick]) -> Vec<Vec4> {
    crate::benchmark::chart::register_font();
    let panel = (PANEL.x * 255.0).round() as u8;
    let mut rgb = vec![panel; 3 * (w * h) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        for (i, tick) in ticks.iter().enumerate() {
            let x = (tick.at.clamp(0.0, 1.0) * (w - 1) as f64).round() as i32;
            // A margin of a quarter em: anti-aliased glyph edges reach past the anchor.
            let margin = (font_px(w) / 4) as i32;
            let (anchor, x) = if i == 0 && tick.at <= 0.0 {
                (HPos::Left, x + margin)
            } else if i + 1 == ticks.len() && tick.at >= 1.0 {
                (HPos::Right, x - margin)
            } else {
                (HPos::Center, x)
            };
            let style = ("sans-serif", font_px(w))
                .into_font()
                .color(&WHITE)
                .pos(Pos::new(anchor, VPos::Top));
            // A missing font leaves the strip blank rather than failing the comparison.
            let _ = root.draw_text(&tick.label, &style, (x, 1));
        }
        let _ = root.present();
    }
    rgb.chunks_exact(3)
        .map(|c| Vec4::new(c[0] as f32, c[1] as f32, c[2] as f32, 255.0) / 255.0)
        .collect()
}

/// The colour map as a CSS `linear-gradient` (left to right) in display values, for the
/// report's HTML colour bars.
pub fn css_gradient(colormap: impl Fn(f64) -> Vec4) -> String {
    let stops: Vec<String> = (0..=16)
        .map(|i| {
            let c = colormap(i as f64 / 16.0);
            let v = |x: f32| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
            format!("#{:02x}{:02x}{:02x}", v(c.x), v(c.y), v(c.z))
        })
        .collect();
    format!("linear-gradient(to right,{})", stops.join(","))
}

/// FLIP's magma colour map at error `t` (0 to 1).
pub(crate) fn magma(t: f64) -> Vec4 {
    let v = t as f32;
    crate::image::metrics::flip_heatmap(&Image::new(1, 1, Vec4::new(v, v, v, 1.0))).pixels[0]
}

/// FLIP's magma map from error 0 to 1, ticks every quarter.
pub fn flip_ticks() -> Vec<Tick> {
    [0.0, 0.25, 0.5, 0.75, 1.0]
        .iter()
        .map(|&t| Tick {
            at: t,
            label: format_number(t),
        })
        .collect()
}

/// The signed difference's map from `-scale` (blue, left) through 0 (black) to `+scale` (red).
pub fn difference_ticks(scale: f64) -> Vec<Tick> {
    let label = |v: f64| {
        let s = format_number(v);
        if v > 0.0 { format!("+{s}") } else { s }
    };
    vec![
        Tick {
            at: 0.0,
            label: label(-scale),
        },
        Tick {
            at: 0.5,
            label: "0".into(),
        },
        Tick {
            at: 1.0,
            label: label(scale),
        },
    ]
}

/// The colour [`crate::image::metrics::signed_difference`] gives a difference of `(2t − 1)·s`.
pub fn difference_color(t: f64) -> Vec4 {
    let v = (2.0 * t - 1.0) as f32;
    Vec4::new(v.max(0.0), 0.0, (-v).max(0.0), 1.0)
}

/// A short label for a number: up to three significant digits, exponent form when tiny or huge.
pub fn format_number(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e4).contains(&a) {
        return format!("{v:.1e}");
    }
    let decimals = (2 - a.log10().floor() as i32).clamp(0, 3) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bar_keeps_the_map_and_spans_the_colour_map() {
        let map = Image::new(64, 40, Vec4::new(0.5, 0.5, 0.5, 1.0));
        let out = with_colorbar(&map, difference_color, &difference_ticks(0.2));
        assert_eq!(out.width, 64);
        assert!(out.height > 40 + 10);
        assert_eq!(&out.pixels[..map.pixels.len()], &map.pixels[..]);
        let band_y = 40 + 2 + 1;
        assert_eq!(out.get(0, band_y), Vec4::new(0.0, 0.0, 1.0, 1.0));
        assert_eq!(out.get(63, band_y), Vec4::new(1.0, 0.0, 0.0, 1.0));
        assert!(out.get(32, band_y).truncate().max_element() < 0.05);
        // The middle tick is drawn in white under the band.
        assert_eq!(out.get(32, 40 + 2 + 6), INK);
        assert_eq!(difference_ticks(0.2)[2].label, "+0.2");
    }

    /// Columns of the label strip that hold text (brighter than the panel).
    fn inked_columns(out: &Image, from_row: u32) -> Vec<u32> {
        (0..out.width)
            .filter(|&x| (from_row..out.height).any(|y| out.get(x, y).x > 0.5))
            .collect()
    }

    #[test]
    fn labels_are_text_inside_the_image_at_both_ends() {
        for width in [64, 300] {
            let map = Image::new(width, 40, Vec4::ZERO);
            let out = with_colorbar(&map, difference_color, &difference_ticks(0.1534));
            let scale = (width / 128).max(1);
            // Below the gap, the band and the ticks.
            let label_top = 40 + 2 * scale + 6 * scale + 2 * scale;
            let ink = inked_columns(&out, label_top);
            // Text at the left end, the middle and the right end: all three labels are drawn.
            let third = width / 3;
            assert!(ink.iter().any(|&x| x < third), "{width}: no left label");
            assert!(ink.iter().any(|&x| x > third && x < 2 * third), "{width}");
            assert!(
                ink.iter().any(|&x| x > 2 * third),
                "{width}: no right label"
            );
            // Neither end label runs into the image edge (it would be cut off there).
            assert!(!ink.contains(&0) && !ink.contains(&(width - 1)), "{ink:?}");
        }
    }

    #[test]
    fn numbers_are_short() {
        assert_eq!(format_number(0.0), "0");
        assert_eq!(format_number(0.25), "0.25");
        assert_eq!(format_number(1.0), "1");
        assert_eq!(format_number(0.1534), "0.153");
        assert_eq!(format_number(-12.345), "-12.3");
        assert_eq!(format_number(0.00012), "1.2e-4");
    }

    #[test]
    fn css_gradient_runs_through_the_map() {
        let g = css_gradient(difference_color);
        assert!(g.starts_with("linear-gradient(to right,#0000ff,"), "{g}");
        assert!(g.ends_with(",#ff0000)") && g.contains(",#000000,"), "{g}");
    }
}
