//! A 3x5 pixel bitmap font for the numbers on colour bars: digits, `.`, `-`, `+` and `e`.

use glam::Vec4;

use crate::image::Image;

/// Glyph width and height in font pixels; glyphs are set one font pixel apart.
pub const GLYPH_W: u32 = 3;
pub const GLYPH_H: u32 = 5;

/// Rows top to bottom, bit 2 = left column.
fn glyph(c: char) -> Option<[u8; 5]> {
    Some(match c {
        '0' => [0b111, 0b101, 0b101, 0b101, 0b111],
        '1' => [0b010, 0b110, 0b010, 0b010, 0b111],
        '2' => [0b111, 0b001, 0b111, 0b100, 0b111],
        '3' => [0b111, 0b001, 0b111, 0b001, 0b111],
        '4' => [0b101, 0b101, 0b111, 0b001, 0b001],
        '5' => [0b111, 0b100, 0b111, 0b001, 0b111],
        '6' => [0b111, 0b100, 0b111, 0b101, 0b111],
        '7' => [0b111, 0b001, 0b010, 0b010, 0b010],
        '8' => [0b111, 0b101, 0b111, 0b101, 0b111],
        '9' => [0b111, 0b101, 0b111, 0b001, 0b111],
        '.' => [0b000, 0b000, 0b000, 0b000, 0b010],
        '-' => [0b000, 0b000, 0b111, 0b000, 0b000],
        '+' => [0b000, 0b010, 0b111, 0b010, 0b000],
        'e' => [0b000, 0b111, 0b111, 0b100, 0b111],
        _ => return None,
    })
}

/// Width in image pixels of `text` drawn at `scale`.
pub fn text_width(text: &str, scale: u32) -> u32 {
    let n = text.chars().count() as u32;
    if n == 0 {
        0
    } else {
        (n * (GLYPH_W + 1) - 1) * scale
    }
}

/// Draws `text` with its top-left corner at `(x, y)`; characters the font lacks are left
/// blank, and pixels outside the image are skipped.
pub fn draw_text(image: &mut Image, x: i64, y: i64, text: &str, scale: u32, color: Vec4) {
    let s = scale as i64;
    for (i, c) in text.chars().enumerate() {
        let Some(rows) = glyph(c) else { continue };
        let gx = x + i as i64 * (GLYPH_W as i64 + 1) * s;
        for (row, bits) in rows.iter().enumerate() {
            for col in 0..GLYPH_W as i64 {
                if bits & (0b100 >> col) == 0 {
                    continue;
                }
                for dy in 0..s {
                    for dx in 0..s {
                        let (px, py) = (gx + col * s + dx, y + row as i64 * s + dy);
                        if px >= 0
                            && py >= 0
                            && (px as u32) < image.width
                            && (py as u32) < image.height
                        {
                            image.set(px as u32, py as u32, color);
                        }
                    }
                }
            }
        }
    }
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
    fn numbers_are_short_and_drawable() {
        assert_eq!(format_number(0.0), "0");
        assert_eq!(format_number(0.25), "0.25");
        assert_eq!(format_number(1.0), "1");
        assert_eq!(format_number(0.1534), "0.153");
        assert_eq!(format_number(-12.345), "-12.3");
        assert_eq!(format_number(0.00012), "1.2e-4");
        for s in ["0.153", "-1.2e-4", "+3"] {
            assert!(s.chars().all(|c| glyph(c).is_some()), "{s}");
        }
    }

    #[test]
    fn text_sets_exactly_the_glyph_pixels() {
        let mut img = Image::new(8, 6, Vec4::ZERO);
        draw_text(&mut img, 0, 0, "1-", 1, Vec4::ONE);
        let lit: usize = img.pixels.iter().filter(|p| p.x == 1.0).count();
        // '1' has 8 pixels, '-' 3.
        assert_eq!(lit, 11);
        assert_eq!(img.get(4, 2), Vec4::ONE);
        assert_eq!(img.get(0, 0), Vec4::ZERO);
        assert_eq!(text_width("1-", 2), 14);
        // Off-image text is clipped, not a panic.
        draw_text(&mut img, -2, 4, "888", 3, Vec4::ONE);
    }
}
