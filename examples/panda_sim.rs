//! A 7-joint spatial arm compiled by the macro: the Panda-like model of
//! `examples/models/panda.toml` (modified DH, full inertia tensors), generated as recursive
//! programs, simulated with RK4 while it falls from a bent pose under gravity.
//!
//! `cargo run --release --example panda_sim`

use robot_sim::nalgebra::SVector;
use robot_sim::{Dynamics, IntegratorKind, SimConfig, ZeroTorque, simulate};

#[robot_sim::model("examples/models/panda.toml")]
pub struct Panda;

fn main() {
    let arm = Panda::default();
    let q0 = SVector::from([0.0, -0.3, 0.0, -1.5, 0.0, 1.5, 0.0]);
    let config = SimConfig::new(IntegratorKind::Rk4, 1e-3, 2.0, q0, SVector::zeros());
    let run = simulate(&arm, &ZeroTorque, &config).expect("a physical arm simulates");
    let samples = run.samples();
    let last = samples.last().expect("samples");
    let e0 = samples[0].kinetic_energy + samples[0].potential_energy;
    let e1 = last.kinetic_energy + last.potential_energy;
    println!(
        "{} ({} joints), RK4 at dt = 1 ms for 2 s",
        Panda::NAME,
        Panda::DOF
    );
    println!("q(2 s)  = {:.4?}", last.q.as_slice());
    println!("qd(2 s) = {:.4?}", last.qd.as_slice());
    println!(
        "end effector at {:.4?} m",
        arm.end_effector_position(&last.q).as_slice()
    );
    println!("energy {e0:.4} J -> {e1:.4} J (viscous friction dissipates)");
    let m = arm.mass_matrix(&last.q);
    println!("M(q) is symmetric: {}", (m - m.transpose()).norm() < 1e-12);
}
