//! How the runs print numbers and units on screen. Shared by `simulate` and `track`.

use robot_sim::nalgebra::SVector;
use robot_symbolic::model::{JointKind, Model};

/// `[a, b]` with 3 decimals.
pub fn fmt_vec<const N: usize>(v: &SVector<f64, N>, dof: usize) -> String {
    let items: Vec<String> = v
        .iter()
        .take(dof)
        .map(|x| format!("{:.3}", if x.abs() < 5e-4 { 0.0 } else { *x }))
        .collect();
    format!("[{}]", items.join(", "))
}

/// "rad", "m", or "rad|m" for the joint positions of the model.
pub fn units(model: &Model) -> (&'static str, &'static str) {
    let rev = model.joints.iter().any(|j| j.kind == JointKind::Revolute);
    let pri = model.joints.iter().any(|j| j.kind == JointKind::Prismatic);
    match (rev, pri) {
        (true, true) => ("rad|m", "rad/s|m/s"),
        (false, true) => ("m", "m/s"),
        _ => ("rad", "rad/s"),
    }
}
