//! Code generation: [`Equations`] -> straight-line programs -> Rust tokens or a [`Tape`].
//!
//! Every output (an entry of M, V, g, ...) is lowered into one shared SSA program ([`ir`])
//! by [`lower`]: terms are grouped by their trigonometric factor, common rational, parameter
//! and state factors are pulled out, equal subexpressions are one node (hash-consing),
//! zeros and ones are folded, the symmetric half of M is not computed twice, and the sine
//! and cosine of each angle combination come from one `sin_cos`. Two backends read the
//! program: [`rust`] emits the body of a generated function (what `#[robot_sim::model]`
//! expands to, see [`expand`]), and [`tape`] compiles it into a compact interpreted
//! [`Tape`] for models loaded at run time. The Rust backend and the expansion are the
//! `expand` feature (on by default; quote and proc-macro2): the run-time path (parsing,
//! deriving, tapes) does without it.
//!
//! ```
//! use robot_symbolic::{Equations, Method, ParamMode, model::Model, codegen};
//! let src = include_str!("../../../models/planar_2r.toml");
//! let model = Model::parse(src, "planar_2r.toml").unwrap().model;
//! let eq = Equations::derive(&model, &ParamMode::Symbolic, Method::NewtonEuler).unwrap();
//! let programs = codegen::program_for(&eq);
//! let tape = programs.gravity.tape();
//! // inputs: the parameters (in `tape.params()` order), then q, then qd
//! let mut inputs: Vec<f64> = model.parameters.iter().map(|p| p.value).collect();
//! inputs.extend([0.0, 0.0, 0.0, 0.0]);
//! let mut g = [0.0; 2];
//! let mut scratch = vec![0.0; tape.scratch_len()];
//! tape.eval(&inputs, &mut g, &mut scratch);
//! assert!((g[0] - 9.81 * (3.0 * 0.5 + 1.0 * 0.4)).abs() < 1e-12);
//! ```

pub mod budget;
#[cfg(feature = "expand")]
pub mod expand;
pub mod ir;
pub mod listing;
pub mod lower;
pub mod recursive;
#[cfg(feature = "expand")]
pub mod rust;
pub mod select;
pub mod solve;
pub mod tape;
pub mod trig;

pub use budget::{Budget, TooLarge};
#[cfg(feature = "expand")]
pub use expand::{ItemInfo, expand_fallback, expand_model};
pub use ir::{Builder, Id, Node, Op, OpCounts, Output, Program, Stage};
pub use select::{Choice, ChooseError, Strategy, UnknownStrategy, choose, choose_within};
pub use tape::Tape;
pub use trig::TrigArg;

use crate::derive::Equations;
use crate::expr::Expr;
use lower::ProgramLowering;

pub use crate::expr::sign;

/// The programs of one derivation, one per function of the `Dynamics` trait.
///
/// Matrices are output row-major with both halves (M's lower half is the upper half's
/// node, computed once). Every program takes the inputs described at [`Tape`].
#[derive(Clone, Debug, PartialEq)]
pub struct Programs {
    /// M(q): `m11, m12, ..., mNN` (N*N).
    pub mass_matrix: Program,
    /// V(q, qd) (N).
    pub other_effects: Program,
    /// C(q, qd), row-major (N*N).
    pub coriolis_matrix: Program,
    /// g(q) (N).
    pub gravity: Program,
    /// F(qd) = b qd + c sign(qd) (N).
    pub friction: Program,
    /// Viscous then Coulomb coefficients (2N), parameters only.
    pub friction_coefficients: Program,
    /// M, V, g, F in one program sharing the trigonometry (N*N + 3N, in that order).
    pub terms: Program,
    /// T(q, qd) (1).
    pub kinetic_energy: Program,
    /// P(q) (1).
    pub potential_energy: Program,
    /// Origins of the link frames 1..=N: `x1, y1, z1, x2, ...` (3N).
    pub joint_positions: Program,
    /// tau = M(q) u + V + F + g with `u` = qdd ([`Op::U`]) (N).
    pub inverse_dynamics: Program,
    /// qdd = M^-1 (u - (V + F + g)) with `u` = tau ([`Op::U`]) (N), then the pivots of
    /// M = L D L^T (N) and the diagonal of M (N), which tell whether M was positive definite.
    pub forward_dynamics: Program,
    /// The end effector's (last link frame's) rotation, row-major (9), then its origin (3).
    pub end_effector_pose: Program,
}

impl Programs {
    /// The programs by the names of the `Dynamics` functions they implement.
    pub fn named(&self) -> [(&'static str, &Program); 13] {
        [
            ("mass_matrix", &self.mass_matrix),
            ("other_effects", &self.other_effects),
            ("coriolis_matrix", &self.coriolis_matrix),
            ("gravity", &self.gravity),
            ("friction", &self.friction),
            ("friction_coefficients", &self.friction_coefficients),
            ("terms", &self.terms),
            ("kinetic_energy", &self.kinetic_energy),
            ("potential_energy", &self.potential_energy),
            ("joint_positions", &self.joint_positions),
            ("inverse_dynamics", &self.inverse_dynamics),
            ("forward_dynamics", &self.forward_dynamics),
            ("end_effector_pose", &self.end_effector_pose),
        ]
    }

    /// Mutable access by name (see [`Programs::named`]).
    pub fn get_mut(&mut self, name: &str) -> Option<&mut Program> {
        Some(match name {
            "mass_matrix" => &mut self.mass_matrix,
            "other_effects" => &mut self.other_effects,
            "coriolis_matrix" => &mut self.coriolis_matrix,
            "gravity" => &mut self.gravity,
            "friction" => &mut self.friction,
            "friction_coefficients" => &mut self.friction_coefficients,
            "terms" => &mut self.terms,
            "kinetic_energy" => &mut self.kinetic_energy,
            "potential_energy" => &mut self.potential_energy,
            "joint_positions" => &mut self.joint_positions,
            "inverse_dynamics" => &mut self.inverse_dynamics,
            "forward_dynamics" => &mut self.forward_dynamics,
            "end_effector_pose" => &mut self.end_effector_pose,
            _ => return None,
        })
    }
}

/// Output names and expressions of a square matrix, using M's symmetry when `symmetric`.
fn matrix<'e>(
    prefix: &str,
    m: &'e [Vec<Expr>],
    symmetric: bool,
) -> Vec<(String, &'e Expr, Option<usize>)> {
    let n = m.len();
    let sep = if n > 9 { "_" } else { "" };
    let mut out = Vec::new();
    for (i, row) in m.iter().enumerate() {
        for (j, e) in row.iter().enumerate() {
            let name = format!("{prefix}{}{sep}{}", i + 1, j + 1);
            // The lower half repeats the upper half's node when the two are equal exactly.
            let mirror = (symmetric && j < i && *e == m[j][i]).then_some(j * n + i);
            out.push((name, e, mirror));
        }
    }
    out
}

/// Builds one program from named outputs (`mirror`: reuse an earlier output's node).
fn build(eq: &Equations, outputs: &[(String, &Expr, Option<usize>)]) -> Program {
    let mut low = ProgramLowering::new(&eq.symbols);
    low.choose_trig(outputs.iter().map(|(_, e, _)| *e));
    let mut outs: Vec<Output> = Vec::with_capacity(outputs.len());
    for (name, e, mirror) in outputs {
        let node = match mirror {
            Some(k) => outs[*k].node,
            None => low.expr(e),
        };
        outs.push(Output {
            name: name.clone(),
            node,
        });
    }
    low.builder.finish(outs)
}

fn vector<'e>(prefix: &str, v: &'e [Expr]) -> Vec<(String, &'e Expr, Option<usize>)> {
    v.iter()
        .enumerate()
        .map(|(i, e)| (format!("{prefix}{}", i + 1), e, None))
        .collect()
}

/// tau = M u + V + F + g and qdd = M^-1 (u - (V + F + g)) from the closed forms.
fn closed_form_dynamics(eq: &Equations) -> (Program, Program) {
    let n = eq.dof();
    let lowered = |low: &mut ProgramLowering<'_>| {
        let all = eq
            .mass_matrix
            .iter()
            .flatten()
            .chain(&eq.other_effects)
            .chain(&eq.gravity)
            .chain(&eq.friction);
        low.choose_trig(all);
        let mut m = vec![Vec::with_capacity(n); n];
        for i in 0..n {
            for j in 0..n {
                let node = if j < i && eq.mass_matrix[i][j] == eq.mass_matrix[j][i] {
                    m[j][i]
                } else {
                    low.expr(&eq.mass_matrix[i][j])
                };
                m[i].push(node);
            }
        }
        let bias: Vec<Id> = (0..n)
            .map(|i| {
                let (v, g, f) = (
                    low.expr(&eq.other_effects[i]),
                    low.expr(&eq.gravity[i]),
                    low.expr(&eq.friction[i]),
                );
                let s = low.builder.add(v, f);
                low.builder.add(s, g)
            })
            .collect();
        let u: Vec<Id> = (0..n).map(|i| low.builder.push(Op::U(i as u16))).collect();
        (m, bias, u)
    };
    let mut low = ProgramLowering::new(&eq.symbols);
    let (m, bias, u) = lowered(&mut low);
    let tau: Vec<Output> = (0..n)
        .map(|i| {
            let mut acc = bias[i];
            for j in 0..n {
                let p = low.builder.mul(m[i][j], u[j]);
                acc = low.builder.add(acc, p);
            }
            Output {
                name: format!("tau{}", i + 1),
                node: acc,
            }
        })
        .collect();
    let id = low.builder.finish(tau);
    let mut low = ProgramLowering::new(&eq.symbols);
    let (m, bias, u) = lowered(&mut low);
    let rhs: Vec<Id> = (0..n).map(|i| low.builder.sub(u[i], bias[i])).collect();
    let (qdd, pivots) = solve::ldl_solve(&mut low.builder, &m, &rhs);
    let mut outs = Vec::new();
    for (prefix, nodes) in [
        ("qdd", qdd),
        ("d", pivots),
        ("mdiag", (0..n).map(|i| m[i][i]).collect()),
    ] {
        outs.extend(nodes.into_iter().enumerate().map(|(i, node)| Output {
            name: format!("{prefix}{}", i + 1),
            node,
        }));
    }
    (id, low.builder.finish(outs))
}

/// The programs for every function of the `Dynamics` trait, from the closed forms.
pub fn program_for(eq: &Equations) -> Programs {
    let m = matrix("m", &eq.mass_matrix, true);
    let v = vector("v", &eq.other_effects);
    let g = vector("g", &eq.gravity);
    let f = vector("f", &eq.friction);
    let mut terms = m.clone();
    for part in [&v, &g, &f] {
        terms.extend(part.iter().cloned());
    }
    let mut coefs = vector("visc", &eq.viscous);
    coefs.extend(vector("coul", &eq.coulomb));
    let positions: Vec<(String, &Expr, Option<usize>)> = eq
        .joint_positions
        .iter()
        .enumerate()
        .flat_map(|(i, p)| {
            ["x", "y", "z"]
                .into_iter()
                .zip(p.iter())
                .map(move |(c, e)| (format!("{c}{}", i + 1), e, None))
        })
        .collect();
    let (inverse_dynamics, forward_dynamics) = closed_form_dynamics(eq);
    let mut pose: Vec<(String, &Expr, Option<usize>)> = Vec::new();
    for (r, row) in eq.end_effector_rotation.iter().enumerate() {
        for (c, e) in row.iter().enumerate() {
            pose.push((format!("r{}{}", r + 1, c + 1), e, None));
        }
    }
    for (a, e) in ["px", "py", "pz"]
        .into_iter()
        .zip(&eq.end_effector_position)
    {
        pose.push((a.to_owned(), e, None));
    }
    Programs {
        inverse_dynamics,
        forward_dynamics,
        end_effector_pose: build(eq, &pose),
        mass_matrix: build(eq, &m),
        other_effects: build(eq, &v),
        coriolis_matrix: build(eq, &matrix("cor", &eq.coriolis, false)),
        gravity: build(eq, &g),
        friction: build(eq, &f),
        friction_coefficients: build(eq, &coefs),
        terms: build(eq, &terms),
        kinetic_energy: build(eq, &[("ke".to_owned(), &eq.kinetic_energy, None)]),
        potential_energy: build(eq, &[("pe".to_owned(), &eq.potential_energy, None)]),
        joint_positions: build(eq, &positions),
    }
}

#[cfg(test)]
mod tests;
