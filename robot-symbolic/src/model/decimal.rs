//! Numbers as text: the shortest decimal that reads back to a value rounded to some
//! significant digits, plain for ordinary magnitudes and with an exponent for very small or
//! very large ones (`2.40741e-35`, never 35 zeros).
//!
//! Values the URDF importer computes (lumped masses, centres of mass and inertias, composed
//! frames) are rounded to [`MODEL_DIGITS`] significant digits, so that the value the dynamics
//! uses is the value printed, and a model written out (`robot-sim import`) reads back to the
//! same model: 0.735522 + 0.73 + 0.015 + 0.015 is 1.495522, not 1.4955219999999998. The
//! rounding moves a value by at most half a unit in the 15th digit (5e-15 relative at
//! worst), of the order of the round-off of the arithmetic that computed it, and far below
//! anything a URDF's 4 to 8 written digits resolve.

/// Significant digits of the values the importer computes.
pub(crate) const MODEL_DIGITS: usize = 15;

/// Significant digits that always read back to the same f64: [`text`] with these is the
/// shortest round-trip text.
pub(crate) const EXACT_DIGITS: usize = 17;

/// Significant digits of numbers in messages.
pub(crate) const MESSAGE_DIGITS: usize = 6;

/// `x` rounded to `digits` significant decimal digits (the f64 nearest to that decimal);
/// -0 is 0, non-finite values stay as they are.
pub(crate) fn round(x: f64, digits: usize) -> f64 {
    if x == 0.0 {
        return 0.0;
    }
    if !x.is_finite() {
        return x;
    }
    format!("{:.*e}", digits.max(1) - 1, x).parse().unwrap_or(x)
}

/// The shortest text that reads back to `round(x, digits)`: plain for 1e-4 <= |x| < 1e15,
/// with an exponent otherwise; 0 (and -0) is `0`. The text is in the grammar of a model
/// file's numbers (`1.5`, `-2.5e-35`).
pub(crate) fn text(x: f64, digits: usize) -> String {
    let y = round(x, digits);
    if y == 0.0 {
        "0".to_owned()
    } else if (1e-4..1e15).contains(&y.abs()) {
        format!("{y}")
    } else {
        format!("{y:e}")
    }
}

/// A few numbers for a message, [`MESSAGE_DIGITS`] significant digits each, `, `-separated.
pub(crate) fn list(values: &[f64]) -> String {
    values
        .iter()
        .map(|&v| text(v, MESSAGE_DIGITS))
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shortest_at_the_precision_asked() {
        assert_eq!(
            text(0.735522 + 0.73 + 0.015 + 0.015, MODEL_DIGITS),
            "1.495522"
        );
        assert_eq!(round(1.4955219999999998, MODEL_DIGITS), 1.495522);
        assert_eq!(text(2.40741e-35, MODEL_DIGITS), "2.40741e-35");
        assert_eq!(
            text(-2.4074100000000002e-35, MESSAGE_DIGITS),
            "-2.40741e-35"
        );
        assert_eq!(text(-0.0, MESSAGE_DIGITS), "0");
        assert_eq!(text(0.1 + 0.2, MODEL_DIGITS), "0.3");
        assert_eq!(
            text(0.0017208742976286557, MODEL_DIGITS),
            "0.00172087429762866"
        );
        assert_eq!(text(1e-5, MODEL_DIGITS), "1e-5");
        assert_eq!(text(1.5e20, MODEL_DIGITS), "1.5e20");
        assert_eq!(text(-12.5, MODEL_DIGITS), "-12.5");
        assert_eq!(list(&[1.0 / 3.0, 0.0, 2e-20]), "0.333333, 0, 2e-20");
        assert_eq!(text(1.4955219999999998, EXACT_DIGITS), "1.4955219999999998");
        assert_eq!(text(0.1, EXACT_DIGITS), "0.1");
        // The text reads back to the rounded value, and rounding again changes nothing.
        for x in [1.0 / 3.0, 2.0_f64.sqrt() * 1e-7, 123456.789e10, -0.1 - 0.2] {
            let r = round(x, MODEL_DIGITS);
            assert_eq!(text(x, MODEL_DIGITS).parse::<f64>().unwrap(), r);
            assert_eq!(round(r, MODEL_DIGITS), r);
            assert!((r - x).abs() <= 5e-15 * x.abs());
        }
    }
}
