//! The plots' pixel font (the plotting crate is built without fonts): digits, minus and dot,
//! 3x5 font pixels each, drawn as squares of `scale` pixels with one font pixel between
//! glyphs. The sweep's, the explorer's and the report's plots all draw their labels with it.

/// The glyph of `c` (`0-9`, `-`, `.`; anything else is blank): rows top to bottom, 3 bits
/// each, the most significant on the left.
pub fn glyph(c: char) -> [u8; 5] {
    match c {
        '0' => [7, 5, 5, 5, 7],
        '1' => [2, 6, 2, 2, 7],
        '2' => [7, 1, 7, 4, 7],
        '3' => [7, 1, 7, 1, 7],
        '4' => [5, 5, 7, 1, 1],
        '5' => [7, 4, 7, 1, 7],
        '6' => [7, 4, 7, 5, 7],
        '7' => [7, 1, 1, 1, 1],
        '8' => [7, 5, 7, 5, 7],
        '9' => [7, 5, 7, 1, 7],
        '-' => [0, 0, 7, 0, 0],
        '.' => [0, 0, 0, 0, 2],
        _ => [0; 5],
    }
}

/// The width in pixels of `text` at `scale` pixels a font pixel.
pub fn text_width(text: &str, scale: i32) -> i32 {
    text.chars().count() as i32 * 4 * scale - scale
}

/// The top-left corners of the lit font pixels of `text`, centred on `x` with its top at `y`,
/// `scale` pixels a font pixel, in drawing order.
pub fn text_pixels(text: &str, x: i32, y: i32, scale: i32) -> Vec<(i32, i32)> {
    let mut v = Vec::new();
    let mut cx = x - text_width(text, scale) / 2;
    for ch in text.chars() {
        for (ry, bits) in glyph(ch).iter().enumerate() {
            for rx in 0..3 {
                if bits & (4 >> rx) != 0 {
                    v.push((cx + rx * scale, y + ry as i32 * scale));
                }
            }
        }
        cx += 4 * scale;
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glyphs_are_centred_and_spaced() {
        assert_eq!(text_width("10", 2), 14);
        // "1" is [2, 6, 2, 2, 7]: its first lit pixel is the top row's middle one.
        let p = text_pixels("1", 0, 0, 3);
        assert_eq!(p[0], (-4 + 3, 0));
        assert_eq!(p.len(), 1 + 2 + 1 + 1 + 3);
        assert!(text_pixels("x", 0, 0, 2).is_empty());
    }
}
