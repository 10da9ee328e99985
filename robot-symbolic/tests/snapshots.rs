//! Snapshots of the derived equations of every model in models/, in the lecture's notation
//! and in LaTeX. The lecture's own terms are pinned exactly by tests/lecture_2r.rs; these
//! pin everything else (energies, other models) against unreviewed change.

use robot_symbolic::{Equations, Method, ParamMode, model::Model, report};

#[test]
fn derived_equations() {
    insta::glob!("../../models", "*.toml", |path| {
        let loaded = Model::load(path).expect("shipped models load");
        let eq =
            Equations::derive(&loaded.model, &ParamMode::Symbolic, Method::NewtonEuler).unwrap();
        insta::assert_snapshot!("text", report::text(&eq));
        insta::assert_snapshot!("latex", report::latex(&eq));
    });
}
