//! The control study on the lecture's arm: computed torque against PD, PD plus gravity and
//! feedforward, moving from hanging down (q = [-pi/2, 0]) to horizontal (q = [0, 0]) along
//! a quintic in 2 s, then holding for 1 s. RK4 at dt = 1 ms; the lecture's friction
//! (viscous and Coulomb). Gains: Kp = 100, Kd = 20 on both joints for every law (N m/rad
//! for the PDs, 1/s^2 and 1/s, i.e. w = 10 rad/s critically damped, for computed torque).
//!
//! Prints rms and max tracking error and max torque per controller, with the exact model
//! and with the controller's masses 20 % too large, and writes out/control/errors.png (the
//! error of joint 1 under each controller) and out/control/errors_mismatch.png.
//!
//! Run with `cargo run --release --example control` (without robot-sim's `plots` feature it
//! prints the tables and writes no plots).

use robot_sim::Dynamics;
use robot_sim::control::profile::{Profile, Shape};
use robot_sim::control::{ClosedLoop, Gains, Law, Tracker, tracking_stats};
use robot_sim::models::Planar2R;
use robot_sim::nalgebra::SVector;
use robot_sim::{IntegratorKind, SimConfig, simulate};

/// Joint 1's error under each controller: the law, the error, the sample times.
type Errors = Vec<(Law, Vec<f64>, Vec<f64>)>;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let plant = Planar2R::default();
    let mut heavy = plant;
    heavy.params.m1 *= 1.2;
    heavy.params.m2 *= 1.2;
    let from = SVector::from([-std::f64::consts::FRAC_PI_2, 0.0]);
    let to = SVector::zeros();
    let path = Profile::point_to_point(Shape::Quintic, from, to, 0.0, 2.0)?;
    let gains = Gains {
        kp: SVector::repeat(100.0),
        kd: SVector::repeat(20.0),
    };
    let config = SimConfig::new(IntegratorKind::Rk4, 1e-3, 3.0, from, SVector::zeros());
    std::fs::create_dir_all("out/control")?;

    for (title, model, file) in [
        ("exact model", &plant, "out/control/errors.png"),
        (
            "controller's masses +20 %",
            &heavy,
            "out/control/errors_mismatch.png",
        ),
    ] {
        println!(
            "{} arm, quintic 2 s + 1 s hold, {title}:",
            plant.model_name()
        );
        println!(
            "  {:<16} {:>22} {:>22} {:>22} {:>18}",
            "controller", "rms |e| [rad]", "max |e| [rad]", "final |e| [rad]", "max |tau| [N m]"
        );
        let mut errors = Vec::new();
        for law in Law::ALL {
            let ctl = Tracker::new(law, gains, path.clone());
            let input = ClosedLoop::new(&ctl, model);
            let traj = simulate(&plant, &input, &config)?;
            let s = tracking_stats(&traj, &path);
            let pair = |v: &[f64]| format!("{:.2e}, {:.2e}", v[0].abs(), v[1].abs());
            println!(
                "  {:<16} {:>22} {:>22} {:>22} {:>18}",
                law.name(),
                pair(&s.rms_error),
                pair(&s.max_error),
                pair(&s.final_error),
                format!("{:.2}, {:.2}", s.max_torque[0], s.max_torque[1]),
            );
            let e1: Vec<f64> = traj
                .samples()
                .iter()
                .map(|x| path.at(x.t).q[0] - x.q[0])
                .collect();
            errors.push((law, e1, traj.times()));
        }
        plot_errors(plant.model_name(), title, file, &errors)?;
    }
    Ok(())
}

/// The plot of joint 1's error under each controller.
#[cfg(feature = "plots")]
fn plot_errors(
    arm: &str,
    title: &str,
    file: &str,
    errors: &Errors,
) -> Result<(), Box<dyn std::error::Error>> {
    use robot_sim::plot::{LinePlot, Rgb, joint_style, write_line_plot_png};
    let times = errors[0].2.clone();
    let t = format!("{arm}: error of joint 1, q_des1 - q1 ({title})");
    let mut plot = LinePlot::new(&t, "time [s]", "e1 [rad]", &times);
    for (i, (law, e, _)) in errors.iter().enumerate() {
        let (color, style) = joint_style(i);
        let color = if i == 1 { Rgb::BLUE } else { color };
        plot = plot.with_series(law.name(), e, style, color);
    }
    write_line_plot_png(std::path::Path::new(file), &plot)?;
    println!("  wrote {file}");
    Ok(())
}

/// Without the `plots` feature there is nothing to draw with.
#[cfg(not(feature = "plots"))]
fn plot_errors(
    _arm: &str,
    _title: &str,
    file: &str,
    _errors: &Errors,
) -> Result<(), Box<dyn std::error::Error>> {
    println!("  not written: {file} (robot-sim's `plots` feature is off)");
    Ok(())
}
