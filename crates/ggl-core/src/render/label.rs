use font8x8::UnicodeFonts;

use crate::render::Image;

/// Draw `text` with the 8×8 bitmap font scaled by `scale`, top-left at `(x, y)`.
pub fn draw_text(img: &mut Image, text: &str, x: usize, y: usize, scale: usize, color: [u8; 3]) {
    let mut cx = x;
    for ch in text.chars() {
        let glyph = font8x8::BASIC_FONTS
            .get(ch)
            .or_else(|| font8x8::BASIC_FONTS.get('?'));
        if let Some(rows) = glyph {
            for (r, bits) in rows.iter().enumerate() {
                for c in 0..8 {
                    if bits >> c & 1 == 1 {
                        for dy in 0..scale {
                            for dx in 0..scale {
                                img.set(
                                    (cx + c * scale + dx) as isize,
                                    (y + r * scale + dy) as isize,
                                    color,
                                );
                            }
                        }
                    }
                }
            }
        }
        cx += 8 * scale;
    }
}

/// Width in pixels of `text` at `scale`.
pub fn text_width(text: &str, scale: usize) -> usize {
    text.chars().count() * 8 * scale
}
