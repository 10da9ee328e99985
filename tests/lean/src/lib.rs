//! A library user's crate: `robot-sim = { default-features = false }` and one attribute.
//!
//! It builds the macro, the `Dynamics` trait, forward dynamics and the integrators over
//! nalgebra alone (no command line, plots, thread pool or text expressions): `.ci/run`
//! builds and tests it, and checks that none of the features' crates are in its tree.

use robot_sim::nalgebra::SVector;
use robot_sim::{
    FrictionModel, IntegratorKind, SimConfig, SimError, Trajectory, ZeroTorque, simulate,
};

/// The planar RRR arm of three uniform rods, `models/planar_3r.toml` of the repository.
#[robot_sim::model("../../models/planar_3r.toml")]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Planar3R;

/// The arm let go at `q0`, at rest, with no torque, for `duration` seconds under `integrator`
/// (samples every millisecond), with the model's friction; for rk45 under the stick-slip law,
/// as `robot-sim simulate` does (exact Coulomb friction makes its steps chatter).
pub fn fall(
    arm: &Planar3R,
    integrator: IntegratorKind,
    q0: [f64; 3],
    duration: f64,
) -> Result<Trajectory<3>, SimError<3>> {
    let mut config = SimConfig::new(
        integrator,
        1e-3,
        duration,
        SVector::from(q0),
        SVector::zeros(),
    );
    if integrator == IntegratorKind::Rk45 {
        config.friction = FrictionModel::StickSlip;
    }
    simulate(arm, &ZeroTorque, &config)
}
