//! Colour bars under error maps: the colour map as a gradient with tick marks and numbers, so
//! that a picture of the difference or the FLIP error can be read without the report.
//!
//! The bar is appended below the map in the map's own display values (written as PNG with the
//! default options): a gap, the gradient band, ticks under it and the labels under the ticks.

use glam::Vec4;

use super::font::{GLYPH_H, draw_text, format_number, text_width};
use crate::image::Image;

const PANEL: Vec4 = Vec4::new(0.12, 0.12, 0.12, 1.0);
const INK: Vec4 = Vec4::ONE;

/// One tick: its place along the bar (0 = left end, 1 = right end) and its label.
#[derive(Debug, Clone, PartialEq)]
pub struct Tick {
    pub at: f64,
    pub label: String,
}

/// `map` with a bar below it showing `colormap(t)` for `t` from 0 (left) to 1 (right).
pub fn with_colorbar(map: &Image, colormap: impl Fn(f64) -> Vec4, ticks: &[Tick]) -> Image {
    let w = map.width.max(1);
    let scale = (w / 128).max(1);
    let gap = 2 * scale;
    let band = (map.height / 16).max(6 * scale);
    let tick_len = 2 * scale;
    let text = GLYPH_H * scale;
    let bar_h = gap + band + tick_len + scale + text + 2 * scale;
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
        let tw = text_width(&tick.label, scale) as i64;
        let left = (x as i64 - tw / 2).clamp(0, (w as i64 - tw).max(0));
        let y = (top + band + tick_len + scale) as i64;
        draw_text(&mut out, left, y, &tick.label, scale, INK);
    }
    out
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
}
