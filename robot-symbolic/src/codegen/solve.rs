//! The unrolled L D L^T solve of forward dynamics, as program nodes: the same
//! factorization and substitution order as `robot_runtime::solve_accelerations`, with
//! the zeros of a sparse M folded away.

use super::ir::{Builder, Id};

/// The solution of `M x = rhs` (M symmetric, lower half read) and the pivots `d_j` of
/// `M = L D L^T`, which are all positive exactly when M is positive definite.
pub fn ldl_solve(b: &mut Builder, m: &[Vec<Id>], rhs: &[Id]) -> (Vec<Id>, Vec<Id>) {
    let n = rhs.len();
    let zero = b.lit(0.0);
    let one = b.lit(1.0);
    let mut l = vec![vec![zero; n]; n];
    let mut d = vec![zero; n];
    let mut inv_d = vec![zero; n];
    for j in 0..n {
        // v_k = l_jk d_k
        let v: Vec<Id> = (0..j).map(|k| b.mul(l[j][k], d[k])).collect();
        let mut dj = m[j][j];
        for k in 0..j {
            let p = b.mul(l[j][k], v[k]);
            dj = b.sub(dj, p);
        }
        d[j] = dj;
        b.name(dj, format!("d{}", j + 1));
        inv_d[j] = b.push(super::ir::Op::Div(one, dj));
        for i in j + 1..n {
            let mut s = m[i][j];
            for k in 0..j {
                let p = b.mul(l[i][k], v[k]);
                s = b.sub(s, p);
            }
            l[i][j] = b.mul(s, inv_d[j]);
        }
    }
    let mut z = vec![zero; n];
    for i in 0..n {
        let mut s = rhs[i];
        for k in 0..i {
            let p = b.mul(l[i][k], z[k]);
            s = b.sub(s, p);
        }
        z[i] = s;
    }
    let mut x = vec![zero; n];
    for i in (0..n).rev() {
        let mut s = b.mul(z[i], inv_d[i]);
        for k in i + 1..n {
            let p = b.mul(l[k][i], x[k]);
            s = b.sub(s, p);
        }
        x[i] = s;
    }
    (x, d)
}
