// Typical use after the attribute must cause no error of its own.
use robot_sim::Dynamics;
use robot_sim::nalgebra::SVector;

#[robot_sim::model("tests/ui/models/unknown-key.toml")]
pub struct Arm;

fn main() {
    let arm = Arm::default();
    let q = SVector::<f64, 1>::zeros();
    println!("{}", arm.mass_matrix(&q) + arm.coriolis_matrix(&q, &q));
    println!(
        "{}",
        arm.gravity(&q) + arm.friction(&q) + arm.other_effects(&q, &q)
    );
}
