//! Prints how long a derivation takes and how big its terms are.
use robot_symbolic::{Equations, Method, ParamMode, model::Model};
use std::time::Instant;

fn main() {
    let path = std::env::args().nth(1).expect("model file");
    let folded = std::env::args().any(|a| a == "--folded");
    let loaded = Model::load(path.as_ref()).unwrap_or_else(|e| panic!("{e}"));
    for w in &loaded.warnings {
        eprintln!("{w}");
    }
    let mode = if folded {
        ParamMode::Folded(Default::default())
    } else {
        ParamMode::Symbolic
    };
    for method in [Method::NewtonEuler, Method::Lagrange] {
        let t = Instant::now();
        let eq = Equations::derive(&loaded.model, &mode, method).unwrap();
        let m: usize = eq
            .mass_matrix
            .iter()
            .flatten()
            .map(|e| e.term_count())
            .sum();
        let v: usize = eq.other_effects.iter().map(|e| e.term_count()).sum();
        let g: usize = eq.gravity.iter().map(|e| e.term_count()).sum();
        let c: usize = eq.coriolis.iter().flatten().map(|e| e.term_count()).sum();
        println!(
            "{method:?}: {:?}  terms M {m} V {v} g {g} C {c}",
            t.elapsed()
        );
        if std::env::args().any(|a| a == "--ne-only") {
            break;
        }
    }
}
