//! 3-vectors and 3x3 matrices of canonical expressions.

use crate::expr::Expr;

/// A 3-vector of expressions.
pub type Vec3 = [Expr; 3];
/// A 3x3 matrix of expressions, row-major.
pub type Mat3 = [[Expr; 3]; 3];

/// The zero vector.
pub fn zero3() -> Vec3 {
    Default::default()
}

/// `a + b`
pub fn add(a: &Vec3, b: &Vec3) -> Vec3 {
    [&a[0] + &b[0], &a[1] + &b[1], &a[2] + &b[2]]
}

/// `s * a` for a scalar expression.
pub fn scale(s: &Expr, a: &Vec3) -> Vec3 {
    [s.mul(&a[0]), s.mul(&a[1]), s.mul(&a[2])]
}

/// `a x b`, skipping zero factors.
pub fn cross(a: &Vec3, b: &Vec3) -> Vec3 {
    let m = |x: &Expr, y: &Expr| {
        if x.is_zero() || y.is_zero() {
            Expr::zero()
        } else {
            x.mul(y)
        }
    };
    [
        &m(&a[1], &b[2]) - &m(&a[2], &b[1]),
        &m(&a[2], &b[0]) - &m(&a[0], &b[2]),
        &m(&a[0], &b[1]) - &m(&a[1], &b[0]),
    ]
}

/// `a . b`
pub fn dot(a: &Vec3, b: &Vec3) -> Expr {
    let mut s = Expr::zero();
    for i in 0..3 {
        if !a[i].is_zero() && !b[i].is_zero() {
            s += &a[i].mul(&b[i]);
        }
    }
    s
}

/// `m v`
pub fn mat_vec(m: &Mat3, v: &Vec3) -> Vec3 {
    [dot(&m[0], v), dot(&m[1], v), dot(&m[2], v)]
}

/// `m^T v`
pub fn mat_t_vec(m: &Mat3, v: &Vec3) -> Vec3 {
    let col = |j: usize| [m[0][j].clone(), m[1][j].clone(), m[2][j].clone()];
    [dot(&col(0), v), dot(&col(1), v), dot(&col(2), v)]
}

/// `a b`
pub fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut out: Mat3 = Default::default();
    for (i, row) in out.iter_mut().enumerate() {
        for (j, e) in row.iter_mut().enumerate() {
            *e = dot(&a[i], &[b[0][j].clone(), b[1][j].clone(), b[2][j].clone()]);
        }
    }
    out
}

/// `a^T b`
pub fn mat_t_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut out: Mat3 = Default::default();
    for (i, row) in out.iter_mut().enumerate() {
        for (j, e) in row.iter_mut().enumerate() {
            *e = dot(
                &[a[0][i].clone(), a[1][i].clone(), a[2][i].clone()],
                &[b[0][j].clone(), b[1][j].clone(), b[2][j].clone()],
            );
        }
    }
    out
}

/// The identity matrix.
pub fn identity() -> Mat3 {
    let mut m: Mat3 = Default::default();
    for (i, row) in m.iter_mut().enumerate() {
        row[i] = Expr::int(1);
    }
    m
}
