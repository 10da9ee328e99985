//! The polynomial pieces that profiles are made of: cubic and quintic segments, the three
//! pieces of a trapezoidal-velocity move, and the merge of per-joint pieces into pieces
//! common to all joints.

use nalgebra::SVector;

use super::Desired;

/// One polynomial piece on `[t0, t1]`, per joint `q(t) = sum_k c[k] (t - t0)^k`.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Piece<const N: usize> {
    pub(super) t0: f64,
    pub(super) t1: f64,
    pub(super) c: [SVector<f64, N>; 6],
}

impl<const N: usize> Piece<N> {
    pub(super) fn eval(&self, t: f64) -> Desired<N> {
        let s = t - self.t0;
        let c = &self.c;
        let q = c[0] + (c[1] + (c[2] + (c[3] + (c[4] + c[5] * s) * s) * s) * s) * s;
        let qd = c[1] + (c[2] * 2.0 + (c[3] * 3.0 + (c[4] * 4.0 + c[5] * (5.0 * s)) * s) * s) * s;
        let qdd = c[2] * 2.0 + (c[3] * 6.0 + (c[4] * 12.0 + c[5] * (20.0 * s)) * s) * s;
        Desired { q, qd, qdd }
    }
}

/// Scalar coefficients of one joint on a piece of length `h`, `[c0..c5]`.
pub(super) type Coeffs = [f64; 6];

/// Cubic from (q0, v0) to (q1, v1) in time h.
pub(super) fn cubic(q0: f64, v0: f64, q1: f64, v1: f64, h: f64) -> Coeffs {
    let d = q1 - q0;
    [
        q0,
        v0,
        (3.0 * d - (2.0 * v0 + v1) * h) / (h * h),
        (-2.0 * d + (v0 + v1) * h) / (h * h * h),
        0.0,
        0.0,
    ]
}

/// Quintic from (q0, v0, a0) to (q1, v1, a1) in time h.
pub(super) fn quintic(q0: f64, v0: f64, a0: f64, q1: f64, v1: f64, a1: f64, h: f64) -> Coeffs {
    let (h2, h3) = (h * h, h * h * h);
    let d = q1 - q0 - v0 * h - 0.5 * a0 * h2;
    let dv = v1 - v0 - a0 * h;
    let da = a1 - a0;
    [
        q0,
        v0,
        0.5 * a0,
        (10.0 * d - 4.0 * dv * h + 0.5 * da * h2) / h3,
        (-15.0 * d + 7.0 * dv * h - da * h2) / (h3 * h),
        (6.0 * d - 3.0 * dv * h + 0.5 * da * h2) / (h3 * h2),
    ]
}

/// The three pieces (accelerate, cruise, decelerate) of one joint's LSPB from q0 to q1 in
/// time `h` with acceleration magnitude `a`: blend time `tb = h/2 - sqrt(a^2 h^2 - 4 a |d|)/(2a)`
/// (needs `a h^2 >= 4 |d|`), cruise velocity `a tb`.
pub(super) fn lspb(q0: f64, q1: f64, h: f64, a: f64) -> [(f64, Coeffs); 3] {
    let d = q1 - q0;
    let s = d.signum();
    let dist = d.abs();
    if dist == 0.0 {
        let hold = [q0, 0.0, 0.0, 0.0, 0.0, 0.0];
        return [(0.0, hold), (0.0, hold), (h, hold)];
    }
    let disc = (a * a * h * h - 4.0 * a * dist).max(0.0);
    let tb = (0.5 * h - disc.sqrt() / (2.0 * a)).clamp(0.0, 0.5 * h);
    let v = a * tb;
    let qb = q0 + s * 0.5 * a * tb * tb;
    let qc = q1 - s * 0.5 * a * tb * tb;
    [
        (tb, [q0, 0.0, s * 0.5 * a, 0.0, 0.0, 0.0]),
        (h - 2.0 * tb, [qb, s * v, 0.0, 0.0, 0.0, 0.0]),
        (tb, [qc, s * v, -s * 0.5 * a, 0.0, 0.0, 0.0]),
    ]
}

/// The shortest time of an LSPB over `dist` with limits `v`, `a` (a triangle if the
/// cruise speed is never reached).
pub fn lspb_min_time(dist: f64, v: f64, a: f64) -> f64 {
    let dist = dist.abs();
    if dist == 0.0 {
        0.0
    } else if dist >= v * v / a {
        dist / v + v / a
    } else {
        2.0 * (dist / a).sqrt()
    }
}

/// Joins per-joint piece lists (each covering the same total time from `t0`) into pieces
/// common to all joints, splitting at every joint's breaks.
pub(super) fn merge<const N: usize>(t0: f64, per_joint: &[Vec<(f64, Coeffs)>]) -> Vec<Piece<N>> {
    // Break times (relative) of every joint.
    let mut cuts: Vec<f64> = Vec::new();
    let mut total = 0.0_f64;
    for pieces in per_joint {
        let mut s = 0.0;
        for (h, _) in pieces {
            s += h;
            cuts.push(s);
        }
        total = total.max(s);
    }
    cuts.retain(|&c| c > 0.0);
    cuts.sort_by(f64::total_cmp);
    cuts.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * total.max(1.0));
    let mut out = Vec::with_capacity(cuts.len());
    let mut start = 0.0;
    for &end in &cuts {
        if end - start <= 1e-12 * total.max(1.0) {
            continue;
        }
        let mid = 0.5 * (start + end);
        let mut c = [SVector::<f64, N>::zeros(); 6];
        for (i, pieces) in per_joint.iter().enumerate() {
            // The joint's piece containing `mid`, re-expanded about `start`.
            let mut s0 = 0.0;
            let mut found = pieces.last().map(|p| (s0, p.1));
            for (h, coeffs) in pieces {
                if mid < s0 + h {
                    found = Some((s0, *coeffs));
                    break;
                }
                s0 += h;
            }
            if let Some((s0, coeffs)) = found {
                let shifted = shift(&coeffs, start - s0);
                for k in 0..6 {
                    c[k][i] = shifted[k];
                }
            }
        }
        out.push(Piece {
            t0: t0 + start,
            t1: t0 + end,
            c,
        });
        start = end;
    }
    if let Some(last) = out.last_mut() {
        last.t1 = t0 + total;
    }
    out
}

/// Coefficients of p(s + d) from those of p(s) (Taylor shift).
pub(super) fn shift(c: &Coeffs, d: f64) -> Coeffs {
    if d == 0.0 {
        return *c;
    }
    let mut out = *c;
    // Repeated synthetic division (Horner's shift).
    for i in 0..6 {
        for j in (i..5).rev() {
            out[j] += d * out[j + 1];
        }
    }
    out
}
