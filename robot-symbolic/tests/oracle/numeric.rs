//! Small numeric helpers for the tests.

/// Matrix times vector.
pub fn mat_vec(m: &[Vec<f64>], v: &[f64]) -> Vec<f64> {
    m.iter()
        .map(|row| row.iter().zip(v).map(|(a, b)| a * b).sum())
        .collect()
}

/// Solves `m x = b` by Gaussian elimination with partial pivoting (panics if singular).
pub fn solve(m: &[Vec<f64>], b: &[f64]) -> Vec<f64> {
    let n = b.len();
    let mut a: Vec<Vec<f64>> = m
        .iter()
        .zip(b)
        .map(|(row, &bi)| {
            let mut r = row.clone();
            r.push(bi);
            r
        })
        .collect();
    for col in 0..n {
        let piv = (col..n)
            .max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))
            .expect("nonempty");
        assert!(a[piv][col] != 0.0, "singular matrix");
        a.swap(col, piv);
        for r in col + 1..n {
            let f = a[r][col] / a[col][col];
            if f != 0.0 {
                for c in col..=n {
                    a[r][c] -= f * a[col][c];
                }
            }
        }
    }
    let mut x = vec![0.0; n];
    for r in (0..n).rev() {
        let s: f64 = (r + 1..n).map(|c| a[r][c] * x[c]).sum();
        x[r] = (a[r][n] - s) / a[r][r];
    }
    x
}

/// The largest magnitude in a vector (0 for an empty one).
pub fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// max |a - b| / max(|b|_inf, floor): a norm-wise relative error.
pub fn rel_err(a: &[f64], b: &[f64], floor: f64) -> f64 {
    assert_eq!(a.len(), b.len());
    let diff = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    diff / max_abs(b).max(floor)
}

/// [`rel_err`] of two matrices, row by row flattened.
pub fn rel_err_mat(a: &[Vec<f64>], b: &[Vec<f64>], floor: f64) -> f64 {
    let fa: Vec<f64> = a.iter().flatten().copied().collect();
    let fb: Vec<f64> = b.iter().flatten().copied().collect();
    rel_err(&fa, &fb, floor)
}

/// A sixth-order central finite difference of `f` at 0 with step `h`: Richardson
/// extrapolation of the central differences with steps h, h/2 (truncation O(h^6)).
pub fn derivative<F: FnMut(f64) -> Vec<f64>>(mut f: F, h: f64) -> Vec<f64> {
    let mut central = |h: f64| -> Vec<f64> {
        let p = f(h);
        let m = f(-h);
        p.iter().zip(&m).map(|(a, b)| (a - b) / (2.0 * h)).collect()
    };
    let d1 = central(h);
    let d2 = central(h / 2.0);
    let d4 = central(h / 4.0);
    // Richardson: D(h/2) + (D(h/2) - D(h)) / 3 removes h^2; then the h^4 term.
    let r1: Vec<f64> = d1.iter().zip(&d2).map(|(a, b)| b + (b - a) / 3.0).collect();
    let r2: Vec<f64> = d2.iter().zip(&d4).map(|(a, b)| b + (b - a) / 3.0).collect();
    r1.iter()
        .zip(&r2)
        .map(|(a, b)| b + (b - a) / 15.0)
        .collect()
}
