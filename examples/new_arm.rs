//! Declaring a new arm end to end: a model file (models/planar_3r.toml, three uniform
//! rods), one attribute, and the generated dynamics.
//!
//! Run with `cargo run --example new_arm`.

use robot_sim::Dynamics;
use robot_sim::nalgebra::SVector;

/// A planar RRR arm; the attribute generates its parameters and dynamics at compile time.
#[robot_sim::model("models/planar_3r.toml")]
pub struct Planar3R;

fn main() {
    let mut arm = Planar3R::default();
    println!(
        "{} ({} joints: {:?})",
        Planar3R::NAME,
        Planar3R::DOF,
        arm.joint_names()
    );
    println!("parameters: {:?}", arm.params);

    let q = SVector::from([0.3, -0.5, 0.8]);
    let qd = SVector::from([0.2, 0.1, -0.4]);
    println!("q = {q:?}");
    println!("M(q) ={}", arm.mass_matrix(&q));
    println!("g(q) ={}", arm.gravity(&q));
    println!("V(q, qd) ={}", arm.other_effects(&q, &qd));
    println!(
        "end effector at {:?}",
        arm.end_effector_position(&q).as_slice()
    );

    // Change a parameter at run time: a heavier last link, no rebuild.
    arm.params.m3 = 2.5;
    println!("with m3 = {}:", arm.params.m3);
    println!("M(q) ={}", arm.mass_matrix(&q));
    println!("g(q) ={}", arm.gravity(&q));

    // Inverse dynamics: the torques holding the arm at q while it moves with qd.
    let tau = arm.inverse_dynamics(&q, &qd, &SVector::zeros());
    println!("tau(q, qd, qdd = 0) ={tau}");
}
