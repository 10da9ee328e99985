#[robot_sim::model("tests/ui/models/good.toml")]
pub struct Arm {
    pub mass: f64,
}

fn main() {}
