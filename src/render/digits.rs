//! Numbers drawn as strokes (seven-segment digits), so that SVG and PNG show the same labels
//! without a font.
use super::{Picture, Primitive, Rgb};

/// The segments of a seven-segment digit, each a stroke between two corners of a 1 x 2 box
/// (x right, y up, origin at the bottom left): a top, b top right, c bottom right, d bottom,
/// e bottom left, f top left, g middle.
const SEGMENTS: [([f64; 2], [f64; 2]); 7] = [
    ([0.0, 2.0], [1.0, 2.0]),
    ([1.0, 2.0], [1.0, 1.0]),
    ([1.0, 1.0], [1.0, 0.0]),
    ([0.0, 0.0], [1.0, 0.0]),
    ([0.0, 0.0], [0.0, 1.0]),
    ([0.0, 1.0], [0.0, 2.0]),
    ([0.0, 1.0], [1.0, 1.0]),
];

/// Which segments (bit k = segment k of [`SEGMENTS`]) light each digit 0 to 9.
const DIGITS: [u8; 10] = [
    0b011_1111, 0b000_0110, 0b101_1011, 0b100_1111, 0b110_0110, 0b110_1101, 0b111_1101, 0b000_0111,
    0b111_1111, 0b110_1111,
];

/// Draws `number` centred on `centre`, `height` tall (world units), in `colour`.
pub fn add_number(
    picture: &mut Picture,
    number: usize,
    centre: [f64; 2],
    height: f64,
    colour: Rgb,
) {
    let text = number.to_string();
    let unit = 0.5 * height;
    let advance = 1.6 * unit;
    let width = advance * text.len() as f64 - 0.6 * unit;
    let left = centre[0] - 0.5 * width;
    let bottom = centre[1] - 0.5 * height;
    for (k, digit) in text.bytes().enumerate() {
        let lit = DIGITS[usize::from(digit - b'0')];
        let x0 = left + advance * k as f64;
        for (s, (a, b)) in SEGMENTS.iter().enumerate() {
            if lit & (1 << s) != 0 {
                picture.push(Primitive::Polyline {
                    points: vec![
                        [x0 + unit * a[0], bottom + unit * a[1]],
                        [x0 + unit * b[0], bottom + unit * b[1]],
                    ],
                    stroke: colour,
                    stroke_width: 0.12 * height,
                });
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An 8 lights every segment, a 1 two; a number is as tall as asked and centred.
    #[test]
    fn digits_light_their_segments_and_fit_their_box() {
        let mut eight = Picture::default();
        add_number(&mut eight, 8, [0.0, 0.0], 2.0, Rgb(0, 0, 0));
        assert_eq!(eight.primitives.len(), 7);
        let mut one = Picture::default();
        add_number(&mut one, 1, [0.0, 0.0], 2.0, Rgb(0, 0, 0));
        assert_eq!(one.primitives.len(), 2);
        let b = eight.bounds(0.0);
        assert!(
            (b[3] - b[1] - 2.0).abs() < 1e-12 && (b[1] + 1.0).abs() < 1e-12,
            "{b:?}"
        );
        assert!((b[0] + b[2]).abs() < 1e-12, "centred: {b:?}");
    }
}
