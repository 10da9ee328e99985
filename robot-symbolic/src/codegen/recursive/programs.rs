//! The recursive program of every function of the `Dynamics` trait.

use super::Chain;
use crate::codegen::Programs;
use crate::codegen::ir::{Id, Op, Program};
use crate::codegen::solve::ldl_solve;
use crate::derive::Arm;

/// Output names of an `n x n` matrix, row-major (`m12`, or `m1_12` beyond 9 joints).
pub fn matrix_names(prefix: &str, n: usize) -> Vec<String> {
    let sep = if n > 9 { "_" } else { "" };
    (0..n)
        .flat_map(|i| (0..n).map(move |j| format!("{prefix}{}{sep}{}", i + 1, j + 1)))
        .collect()
}

/// Output names of an `n`-vector (`g1`, `g2`, ...).
pub fn vector_names(prefix: &str, n: usize) -> Vec<String> {
    (0..n).map(|i| format!("{prefix}{}", i + 1)).collect()
}

fn named(names: Vec<String>, nodes: impl IntoIterator<Item = Id>) -> Vec<(String, Id)> {
    names.into_iter().zip(nodes).collect()
}

/// The forward-dynamics program: qdd (N), then the pivots of M = L D L^T (N), then the
/// diagonal of M (N), for the positive-definiteness check of the caller.
pub fn forward_dynamics(chain: &mut Chain<'_>, m: &[Vec<Id>], bias: &[Id]) -> Vec<(String, Id)> {
    let n = chain.dof();
    let tau = chain.inputs(Op::U);
    let b = &mut chain.low.builder;
    let rhs: Vec<Id> = (0..n).map(|i| b.sub(tau[i], bias[i])).collect();
    let (qdd, pivots) = ldl_solve(b, m, &rhs);
    let diag: Vec<Id> = (0..n).map(|i| m[i][i]).collect();
    let mut out = named(vector_names("qdd", n), qdd);
    out.extend(named(vector_names("d", n), pivots));
    out.extend(named(vector_names("mdiag", n), diag));
    out
}

/// Every program by the recursive algorithms.
pub fn programs(arm: &Arm) -> Programs {
    let n = arm.dof();
    let build = |f: &dyn Fn(&mut Chain<'_>) -> Vec<(String, Id)>| -> Program {
        let mut c = Chain::new(arm);
        let outs = f(&mut c);
        c.finish(outs)
    };
    let flat = |m: Vec<Vec<Id>>| m.into_iter().flatten().collect::<Vec<_>>();
    Programs {
        mass_matrix: build(&|c| named(matrix_names("m", n), flat(c.mass_matrix()))),
        other_effects: build(&|c| {
            let qd = c.inputs(Op::Qd);
            named(vector_names("v", n), c.rnea(Some(&qd), None, false))
        }),
        coriolis_matrix: build(&|c| {
            let qd = c.inputs(Op::Qd);
            named(matrix_names("cor", n), flat(c.coriolis_matrix(&qd)))
        }),
        gravity: build(&|c| named(vector_names("g", n), c.rnea(None, None, true))),
        friction: build(&|c| {
            let qd = c.inputs(Op::Qd);
            named(vector_names("f", n), c.friction(&qd))
        }),
        friction_coefficients: build(&|c| {
            let mut out = named(
                vector_names("visc", n),
                c.links.iter().map(|l| l.viscous).collect::<Vec<_>>(),
            );
            out.extend(named(
                vector_names("coul", n),
                c.links.iter().map(|l| l.coulomb).collect::<Vec<_>>(),
            ));
            out
        }),
        terms: build(&|c| {
            let qd = c.inputs(Op::Qd);
            let mut out = named(matrix_names("m", n), flat(c.mass_matrix()));
            out.extend(named(vector_names("v", n), c.rnea(Some(&qd), None, false)));
            out.extend(named(vector_names("g", n), c.rnea(None, None, true)));
            out.extend(named(vector_names("f", n), c.friction(&qd)));
            out
        }),
        kinetic_energy: build(&|c| {
            let qd = c.inputs(Op::Qd);
            vec![("ke".to_owned(), c.kinetic_energy(&qd))]
        }),
        potential_energy: build(&|c| vec![("pe".to_owned(), c.potential_energy())]),
        joint_positions: build(&|c| {
            let w = c.world_frames();
            let names = (0..n).flat_map(|i| ["x", "y", "z"].map(|a| format!("{a}{}", i + 1)));
            names.zip(w.origin.into_iter().flatten()).collect()
        }),
        inverse_dynamics: build(&|c| {
            let (qd, qdd) = (c.inputs(Op::Qd), c.inputs(Op::U));
            let t = c.rnea(Some(&qd), Some(&qdd), true);
            let f = c.friction(&qd);
            let tau = super::add_all(&mut c.low.builder, &t, &f);
            named(vector_names("tau", n), tau)
        }),
        // CRBA + L D L^T wins for short chains, ABA for long ones: build both, keep the
        // cheaper.
        forward_dynamics: {
            let crba = build(&|c| {
                let qd = c.inputs(Op::Qd);
                let m = c.mass_matrix();
                let bias = c.rnea(Some(&qd), None, true);
                let f = c.friction(&qd);
                let bias = super::add_all(&mut c.low.builder, &bias, &f);
                forward_dynamics(c, &m, &bias)
            });
            let aba = build(&|c| {
                let (qd, tau) = (c.inputs(Op::Qd), c.inputs(Op::U));
                let f = c.friction(&qd);
                let b = &mut c.low.builder;
                let net: Vec<Id> = (0..n).map(|i| b.sub(tau[i], f[i])).collect();
                let (qdd, d) = c.aba(&qd, &net);
                let mut out = named(vector_names("qdd", n), qdd);
                out.extend(named(vector_names("d", n), d.clone()));
                // The pivots are their own scale for the positive-definiteness check.
                out.extend(named(vector_names("dscale", n), d));
                out
            });
            if aba.op_counts().total() < crba.op_counts().total() {
                aba
            } else {
                crba
            }
        },
        end_effector_pose: build(&|c| {
            let w = c.world_frames();
            let (rot, o) = c.end_effector(&w);
            let mut out = Vec::new();
            for r in 0..3 {
                for col in 0..3 {
                    out.push((format!("r{}{}", r + 1, col + 1), rot[col][r]));
                }
            }
            out.extend(["px", "py", "pz"].map(String::from).into_iter().zip(o));
            out
        }),
    }
}
