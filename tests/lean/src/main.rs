//! Lets the planar 3R fall from horizontal for 2 s (RK4) and prints where it ends.

use robot_sim::{Dynamics, IntegratorKind};
use robot_sim_lean::{Planar3R, fall};

fn main() {
    let arm = Planar3R::default();
    let run = match fall(&arm, IntegratorKind::Rk4, [0.0, 0.0, 0.0], 2.0) {
        Ok(run) => run,
        Err(e) => {
            eprintln!("robot-sim-lean: {e}");
            std::process::exit(1);
        }
    };
    let first = run.samples()[0];
    let last = *run.last().expect("a run has samples");
    println!(
        "{} ({} joints, {} samples)",
        Planar3R::NAME,
        Planar3R::DOF,
        run.len()
    );
    println!("q(2 s) = {:?}", last.q.as_slice());
    println!(
        "energy: {:.6} J at t = 0, {:.6} J at t = 2 s (friction dissipates)",
        first.total_energy(),
        last.total_energy()
    );
    println!(
        "end effector at {:?}",
        arm.end_effector_position(&last.q).as_slice()
    );
}
