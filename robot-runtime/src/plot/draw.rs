//! Drawing helpers shared by the line plots and the animations: dash patterns, pieces of
//! long polylines, tick labels.

use plotters::prelude::*;

/// The result of a plotters drawing call on the in-memory bitmap.
pub(crate) type DrawResult<T> =
    Result<T, DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>>;

/// Overlapping pieces of a polyline (each shares its last point with the next).
///
/// plotters fills a thick polyline as one polygon, so where a long path crosses
/// itself the overlap is left unfilled; short pieces avoid that.
pub(crate) fn polyline_chunks<T>(points: &[T]) -> impl Iterator<Item = &[T]> {
    const PIECE: usize = 16;
    let n = points.len();
    (0..n.saturating_sub(1))
        .step_by(PIECE - 1)
        .map(move |start| &points[start..(start + PIECE).min(n)])
}

/// A tick label formatter for an axis spanning `span`: enough decimals for ticks
/// about a tenth of the span apart (plus two for finer steps), trailing zeros
/// removed, no `-0`.
pub(crate) fn tick_format(span: f64) -> impl Fn(&f64) -> String {
    let step = (span / 10.0).abs();
    let decimals = if step > 0.0 && step.is_finite() {
        (-step.log10().floor()).clamp(0.0, 12.0) as usize + 2
    } else {
        3
    };
    move |v: &f64| {
        let mut s = format!("{v:.decimals$}");
        if s.contains('.') {
            let trimmed = s.trim_end_matches('0').trim_end_matches('.').len();
            s.truncate(trimmed);
        }
        if s == "-0" {
            s = "0".to_string();
        }
        s
    }
}

/// Whether element `k` of a dash pattern is drawn (even elements are).
fn is_on(k: usize) -> bool {
    k & 1 == 0
}

/// Splits a polyline into the "on" pieces of a dash pattern (lengths in the same
/// units as the points, alternating on/off, starting with on).
pub(crate) fn dash(points: &[(f64, f64)], pattern: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    if points.len() < 2 || pattern.is_empty() || pattern.iter().any(|&p| p <= 0.0 || !p.is_finite())
    {
        if points.len() >= 2 {
            out.push(points.to_vec());
        }
        return out;
    }
    let mut k = 0usize; // pattern index; even = on
    let mut left = pattern[0]; // length left in the current pattern element
    let mut current: Vec<(f64, f64)> = vec![points[0]];
    for seg in points.windows(2) {
        let (a, b) = (seg[0], seg[1]);
        let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        let mut done = 0.0; // distance along this segment already consumed
        while len - done > left {
            done += left;
            let t = done / len;
            let p = (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t);
            if is_on(k) {
                current.push(p);
                out.push(std::mem::take(&mut current));
            } else {
                current = vec![p];
            }
            k = (k + 1) % pattern.len();
            left = pattern[k];
        }
        left -= len - done;
        if is_on(k) {
            current.push(b);
        }
    }
    if is_on(k) && current.len() >= 2 {
        out.push(current);
    }
    out
}
