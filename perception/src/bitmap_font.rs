//! A tiny built-in 5 × 7 bitmap font (digits, capital letters and a little punctuation) for
//! the labels of [`render`](crate::render), so that pictures carry text without a font
//! dependency. Lower-case letters are drawn as capitals; a character without a glyph is
//! drawn as a hollow box.

/// Glyph width in font pixels.
pub const GLYPH_WIDTH: usize = 5;
/// Glyph height in font pixels.
pub const GLYPH_HEIGHT: usize = 7;
/// Font pixels between two glyphs.
pub const GLYPH_GAP: usize = 1;

/// The glyphs: seven rows of five, `#` set.
#[rustfmt::skip]
const GLYPHS: [(char, [&str; GLYPH_HEIGHT]); 46] = [
    ('0', [".###.", "#...#", "#..##", "#.#.#", "##..#", "#...#", ".###."]),
    ('1', ["..#..", ".##..", "..#..", "..#..", "..#..", "..#..", ".###."]),
    ('2', [".###.", "#...#", "....#", "...#.", "..#..", ".#...", "#####"]),
    ('3', ["#####", "...#.", "..#..", "...#.", "....#", "#...#", ".###."]),
    ('4', ["...#.", "..##.", ".#.#.", "#..#.", "#####", "...#.", "...#."]),
    ('5', ["#####", "#....", "####.", "....#", "....#", "#...#", ".###."]),
    ('6', ["..##.", ".#...", "#....", "####.", "#...#", "#...#", ".###."]),
    ('7', ["#####", "....#", "...#.", "..#..", ".#...", ".#...", ".#..."]),
    ('8', [".###.", "#...#", "#...#", ".###.", "#...#", "#...#", ".###."]),
    ('9', [".###.", "#...#", "#...#", ".####", "....#", "...#.", ".##.."]),
    ('A', [".###.", "#...#", "#...#", "#####", "#...#", "#...#", "#...#"]),
    ('B', ["####.", "#...#", "#...#", "####.", "#...#", "#...#", "####."]),
    ('C', [".###.", "#...#", "#....", "#....", "#....", "#...#", ".###."]),
    ('D', ["###..", "#..#.", "#...#", "#...#", "#...#", "#..#.", "###.."]),
    ('E', ["#####", "#....", "#....", "####.", "#....", "#....", "#####"]),
    ('F', ["#####", "#....", "#....", "####.", "#....", "#....", "#...."]),
    ('G', [".###.", "#...#", "#....", "#.###", "#...#", "#...#", ".####"]),
    ('H', ["#...#", "#...#", "#...#", "#####", "#...#", "#...#", "#...#"]),
    ('I', [".###.", "..#..", "..#..", "..#..", "..#..", "..#..", ".###."]),
    ('J', ["..###", "...#.", "...#.", "...#.", "...#.", "#..#.", ".##.."]),
    ('K', ["#...#", "#..#.", "#.#..", "##...", "#.#..", "#..#.", "#...#"]),
    ('L', ["#....", "#....", "#....", "#....", "#....", "#....", "#####"]),
    ('M', ["#...#", "##.##", "#.#.#", "#.#.#", "#...#", "#...#", "#...#"]),
    ('N', ["#...#", "#...#", "##..#", "#.#.#", "#..##", "#...#", "#...#"]),
    ('O', [".###.", "#...#", "#...#", "#...#", "#...#", "#...#", ".###."]),
    ('P', ["####.", "#...#", "#...#", "####.", "#....", "#....", "#...."]),
    ('Q', [".###.", "#...#", "#...#", "#...#", "#.#.#", "#..#.", ".##.#"]),
    ('R', ["####.", "#...#", "#...#", "####.", "#.#..", "#..#.", "#...#"]),
    ('S', [".####", "#....", "#....", ".###.", "....#", "....#", "####."]),
    ('T', ["#####", "..#..", "..#..", "..#..", "..#..", "..#..", "..#.."]),
    ('U', ["#...#", "#...#", "#...#", "#...#", "#...#", "#...#", ".###."]),
    ('V', ["#...#", "#...#", "#...#", "#...#", "#...#", ".#.#.", "..#.."]),
    ('W', ["#...#", "#...#", "#...#", "#.#.#", "#.#.#", "#.#.#", ".#.#."]),
    ('X', ["#...#", "#...#", ".#.#.", "..#..", ".#.#.", "#...#", "#...#"]),
    ('Y', ["#...#", "#...#", ".#.#.", "..#..", "..#..", "..#..", "..#.."]),
    ('Z', ["#####", "....#", "...#.", "..#..", ".#...", "#....", "#####"]),
    (' ', [".....", ".....", ".....", ".....", ".....", ".....", "....."]),
    ('.', [".....", ".....", ".....", ".....", ".....", ".##..", ".##.."]),
    (',', [".....", ".....", ".....", ".....", ".##..", "..#..", ".#..."]),
    (':', [".....", ".##..", ".##..", ".....", ".##..", ".##..", "....."]),
    ('-', [".....", ".....", ".....", "#####", ".....", ".....", "....."]),
    ('+', [".....", "..#..", "..#..", "#####", "..#..", "..#..", "....."]),
    ('/', [".....", "....#", "...#.", "..#..", ".#...", "#....", "....."]),
    ('(', ["...#.", "..#..", ".#...", ".#...", ".#...", "..#..", "...#."]),
    (')', [".#...", "..#..", "...#.", "...#.", "...#.", "..#..", ".#..."]),
    ('=', [".....", ".....", "#####", ".....", "#####", ".....", "....."]),
];

/// Drawn for a character without a glyph.
const MISSING: [&str; GLYPH_HEIGHT] = [
    "#####", "#...#", "#...#", "#...#", "#...#", "#...#", "#####",
];

fn glyph(c: char) -> &'static [&'static str; GLYPH_HEIGHT] {
    let c = c.to_ascii_uppercase();
    GLYPHS
        .iter()
        .find(|(g, _)| *g == c)
        .map_or(&MISSING, |(_, rows)| rows)
}

/// True when `c` has a glyph of its own (lower-case letters have their capital's).
#[cfg(test)]
fn has_glyph(c: char) -> bool {
    let c = c.to_ascii_uppercase();
    GLYPHS.iter().any(|(g, _)| *g == c)
}

/// Size of `text` drawn at `scale` (screen pixels per font pixel): `(width, height)`.
pub fn text_size(text: &str, scale: usize) -> (usize, usize) {
    let n = text.chars().count();
    let width = if n == 0 {
        0
    } else {
        n * (GLYPH_WIDTH + GLYPH_GAP) - GLYPH_GAP
    };
    (width * scale, GLYPH_HEIGHT * scale)
}

/// Calls `set(col, row)` for every screen pixel of `text` drawn with its top left corner at
/// `(col, row)`, each font pixel a `scale × scale` block.
pub fn draw_text(text: &str, col: i64, row: i64, scale: usize, mut set: impl FnMut(i64, i64)) {
    let scale = scale.max(1);
    let step = ((GLYPH_WIDTH + GLYPH_GAP) * scale) as i64;
    for (k, c) in text.chars().enumerate() {
        let left = col + k as i64 * step;
        for (r, line) in glyph(c).iter().enumerate() {
            for (q, bit) in line.bytes().enumerate() {
                if bit != b'#' {
                    continue;
                }
                for dy in 0..scale {
                    for dx in 0..scale {
                        set(
                            left + (q * scale + dx) as i64,
                            row + (r * scale + dy) as i64,
                        );
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_glyph_is_five_by_seven_and_listed_once() {
        for (c, rows) in &GLYPHS {
            assert!(rows.iter().all(|r| r.len() == GLYPH_WIDTH), "{c}");
            assert_eq!(GLYPHS.iter().filter(|(g, _)| g == c).count(), 1, "{c}");
        }
        assert!(('0'..='9').chain('A'..='Z').all(has_glyph));
        assert!(has_glyph('m') && !has_glyph('~'));
    }

    #[test]
    fn text_is_drawn_glyph_by_glyph_at_its_scale() {
        let mut set = Vec::new();
        draw_text("1-", 10, 20, 2, |c, r| set.push((c, r)));
        // '1' has 10 font pixels, '-' 5; each a 2 × 2 block.
        assert_eq!(set.len(), 4 * 15);
        assert_eq!(text_size("1-", 2), (22, 14));
        // The '-' row is row 3 of the glyph; its first pixel starts the second glyph.
        assert!(set.contains(&(10 + 12, 20 + 6)));
        assert!(
            set.iter()
                .all(|&(c, r)| (10..32).contains(&c) && (20..34).contains(&r))
        );
    }
}
