//! Times the parts of a Newton-Euler derivation.
use robot_symbolic::derive::{Arm, coriolis_matrix, newton_euler::rnea, vec3::zero3};
use robot_symbolic::expr::{Expr, Var};
use robot_symbolic::{ParamMode, model::Model};
use std::time::Instant;

fn main() {
    let path = std::env::args().nth(1).expect("model file");
    let loaded = Model::load(path.as_ref()).unwrap_or_else(|e| panic!("{e}"));
    let arm = Arm::new(&loaded.model, &ParamMode::Folded(Default::default())).unwrap();
    let n = arm.dof();
    let zeros = vec![Expr::zero(); n];
    let t = Instant::now();
    let mut cols = Vec::new();
    for j in 0..n {
        let mut e = zeros.clone();
        e[j] = Expr::int(1);
        cols.push(rnea(&arm, &zeros, &e, &zero3()));
    }
    let m: Vec<Vec<Expr>> = (0..n)
        .map(|i| (0..n).map(|j| cols[j][i].clone()).collect())
        .collect();
    println!(
        "M: {:?} terms {}",
        t.elapsed(),
        m.iter().flatten().map(|e| e.len()).sum::<usize>()
    );
    let t = Instant::now();
    let up = arm.gravity.clone().map(|g| -&g);
    let g = rnea(&arm, &zeros, &zeros, &up);
    println!(
        "g: {:?} terms {}",
        t.elapsed(),
        g.iter().map(|e| e.len()).sum::<usize>()
    );
    let t = Instant::now();
    let c = coriolis_matrix(&arm.symbols, &m);
    println!(
        "C: {:?} terms {}",
        t.elapsed(),
        c.iter().flatten().map(|e| e.len()).sum::<usize>()
    );
    let t = Instant::now();
    let qd: Vec<Expr> = (0..n).map(|i| Expr::var(Var::Qd(i as u16))).collect();
    let v = rnea(&arm, &qd, &zeros, &zero3());
    println!(
        "V: {:?} terms {}",
        t.elapsed(),
        v.iter().map(|e| e.len()).sum::<usize>()
    );
}
