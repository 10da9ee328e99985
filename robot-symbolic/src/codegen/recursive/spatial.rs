//! 3-vectors, symmetric 3x3 matrices and elementary rotations over program nodes.
//!
//! Every operation goes through the [`Builder`], which folds zeros, ones and signs: a
//! rotation about x by pi/2 is a signed permutation here and costs nothing, a zero centre
//! of mass component removes its products.

use crate::codegen::ir::{Builder, Id};
use crate::lowering::plane;

/// A 3-vector of nodes.
pub type V3 = [Id; 3];

/// A symmetric 3x3 matrix of nodes: `[xx, xy, xz, yy, yz, zz]`.
pub type Sym3 = [Id; 6];

/// Index into [`Sym3`] of entry `(r, c)`.
pub const fn sym_index(r: usize, c: usize) -> usize {
    let (r, c) = if r <= c { (r, c) } else { (c, r) };
    match (r, c) {
        (0, 0) => 0,
        (0, 1) => 1,
        (0, 2) => 2,
        (1, 1) => 3,
        (1, 2) => 4,
        _ => 5,
    }
}

/// Vector arithmetic over a builder.
pub trait VecOps {
    /// The builder.
    fn builder(&mut self) -> &mut Builder;

    /// The zero vector.
    fn zero3(&mut self) -> V3 {
        let z = self.builder().lit(0.0);
        [z; 3]
    }

    /// `x + y`.
    fn add3(&mut self, x: V3, y: V3) -> V3 {
        let b = self.builder();
        [b.add(x[0], y[0]), b.add(x[1], y[1]), b.add(x[2], y[2])]
    }

    /// `x - y`.
    fn sub3(&mut self, x: V3, y: V3) -> V3 {
        let b = self.builder();
        [b.sub(x[0], y[0]), b.sub(x[1], y[1]), b.sub(x[2], y[2])]
    }

    /// `s x`.
    fn scale3(&mut self, s: Id, x: V3) -> V3 {
        let b = self.builder();
        [b.mul(s, x[0]), b.mul(s, x[1]), b.mul(s, x[2])]
    }

    /// `x . y`.
    fn dot3(&mut self, x: V3, y: V3) -> Id {
        let b = self.builder();
        let (p, q, r) = (b.mul(x[0], y[0]), b.mul(x[1], y[1]), b.mul(x[2], y[2]));
        let s = b.add(p, q);
        b.add(s, r)
    }

    /// `x cross y`.
    fn cross(&mut self, x: V3, y: V3) -> V3 {
        let b = self.builder();
        let pairs = [(1, 2), (2, 0), (0, 1)];
        std::array::from_fn(|k| {
            let (i, j) = pairs[k];
            let (p, q) = (b.mul(x[i], y[j]), b.mul(x[j], y[i]));
            b.sub(p, q)
        })
    }

    /// `S x` for a symmetric matrix.
    fn sym_mul(&mut self, s: Sym3, x: V3) -> V3 {
        let b = self.builder();
        std::array::from_fn(|r| {
            let t: Vec<Id> = (0..3).map(|c| b.mul(s[sym_index(r, c)], x[c])).collect();
            let s01 = b.add(t[0], t[1]);
            b.add(s01, t[2])
        })
    }

    /// `x + y` for symmetric matrices.
    fn sym_add(&mut self, x: Sym3, y: Sym3) -> Sym3 {
        let b = self.builder();
        std::array::from_fn(|k| b.add(x[k], y[k]))
    }

    /// The inertia about point O of a body given about O' = O + p: mass `m`, first moment
    /// `h` about O' (`m` times the centre of mass relative to O'), inertia `inertia` about
    /// O'. Returns the first moment and the inertia about O (same axes):
    /// `h' = h + m p`, `I' = I - [p]x[h]x - [h]x[p]x - m [p]x[p]x`.
    fn shift_inertia(&mut self, m: Id, h: V3, inertia: Sym3, p: V3) -> (V3, Sym3) {
        let mp = self.scale3(m, p);
        let h2 = self.add3(h, mp);
        // Diagonal: I_xx + p_y t_y + p_z t_z with t = h + h'; off-diagonal:
        // I_xy - p_x h_y - p_y h'_x.
        let t = self.add3(h, h2);
        let b = self.builder();
        let mut out = inertia;
        for (r, (i, j)) in [(0usize, (1usize, 2usize)), (1, (0, 2)), (2, (0, 1))] {
            let (x, y) = (b.mul(p[i], t[i]), b.mul(p[j], t[j]));
            let s = b.add(x, y);
            let k = sym_index(r, r);
            out[k] = b.add(inertia[k], s);
        }
        for (r, c) in [(0, 1), (0, 2), (1, 2)] {
            let (x, y) = (b.mul(p[r], h[c]), b.mul(p[c], h2[r]));
            let s = b.add(x, y);
            let k = sym_index(r, c);
            out[k] = b.sub(inertia[k], s);
        }
        (h2, out)
    }
}

impl VecOps for Builder {
    fn builder(&mut self) -> &mut Builder {
        self
    }
}

/// An elementary rotation about a coordinate axis by an angle with these cosine and sine
/// nodes.
#[derive(Clone, Copy, Debug)]
pub struct Elementary {
    /// The axis: 0 = x, 1 = y, 2 = z.
    pub axis: usize,
    /// cos of the angle.
    pub c: Id,
    /// sin of the angle.
    pub s: Id,
}

impl Elementary {
    /// `R x` (`transpose`: `R^T x`).
    pub fn apply(&self, b: &mut Builder, x: V3, transpose: bool) -> V3 {
        // In the rotation's plane (i, j): R = [[c, -s], [s, c]].
        let (i, j) = plane(self.axis);
        let (c, s) = (self.c, self.s);
        let (ci, sj, si, cj) = (
            b.mul(c, x[i]),
            b.mul(s, x[j]),
            b.mul(s, x[i]),
            b.mul(c, x[j]),
        );
        let mut out = x;
        if transpose {
            out[i] = b.add(ci, sj);
            out[j] = b.sub(cj, si);
        } else {
            out[i] = b.sub(ci, sj);
            out[j] = b.add(si, cj);
        }
        out
    }
}

/// A rotation as a product of elementary rotations, `R = E0 E1 ...`.
#[derive(Clone, Debug)]
pub struct Rotation(pub Vec<Elementary>);

impl Rotation {
    /// `R x`.
    pub fn apply(&self, b: &mut Builder, x: V3) -> V3 {
        self.0.iter().rev().fold(x, |v, e| e.apply(b, v, false))
    }

    /// `R^T x`.
    pub fn apply_t(&self, b: &mut Builder, x: V3) -> V3 {
        self.0.iter().fold(x, |v, e| e.apply(b, v, true))
    }

    /// `R S R^T` for a symmetric matrix (only the upper triangle is kept; nodes of the
    /// lower one are dead and dropped when the program is finished).
    pub fn apply_sym(&self, b: &mut Builder, s: Sym3) -> Sym3 {
        // Columns of R S, then R times each row of it (R S R^T = R (R S)^T, S symmetric).
        let cols: Vec<V3> = (0..3)
            .map(|c| {
                let col = [s[sym_index(0, c)], s[sym_index(1, c)], s[sym_index(2, c)]];
                self.apply(b, col)
            })
            .collect();
        let rows: Vec<V3> = (0..3)
            .map(|r| self.apply(b, [cols[0][r], cols[1][r], cols[2][r]]))
            .collect();
        // rows[r] is column r of R S R^T, i.e. entry (k, r) at index k.
        [
            rows[0][0], rows[1][0], rows[2][0], rows[1][1], rows[2][1], rows[2][2],
        ]
    }

    /// `W R` for a matrix `W` given by its columns.
    pub fn right_of(&self, b: &mut Builder, w: [V3; 3]) -> [V3; 3] {
        // W E for an elementary E mixes two columns: in the plane (i, j),
        // [w_i, w_j] [[c, -s], [s, c]] = [c w_i + s w_j, -s w_i + c w_j].
        self.0.iter().fold(w, |w, e| {
            let (i, j) = plane(e.axis);
            let mut out = w;
            for k in 0..3 {
                let (ci, sj, si, cj) = (
                    b.mul(e.c, w[i][k]),
                    b.mul(e.s, w[j][k]),
                    b.mul(e.s, w[i][k]),
                    b.mul(e.c, w[j][k]),
                );
                out[i][k] = b.add(ci, sj);
                out[j][k] = b.sub(cj, si);
            }
            out
        })
    }
}
