//! The flags of `track`.

use clap::Args;
use std::path::PathBuf;

const AFTER_HELP: &str = "\
Examples:
  robot-sim track                                     # lecture arm: hanging down -> horizontal
  robot-sim track examples/urdf/ur5_robot.urdf        # from 0 (within the limits), 0.5 rad per joint
  robot-sim track --controller pd-gravity --kp 200 --kd 30
  robot-sim track --controller feedforward --controller-set m2=1.2   # model mismatch
  robot-sim track planar_2r --from -pi/2,0 --to 0.5,0.8 --profile trapezoid --move-time 1.5
  robot-sim track --via -0.8,0.9 --to 0,0 --move-time 3
  robot-sim track --scenario scenarios/track-mismatch.toml

Controllers (e = q_des - q):
  computed-torque  tau = M(q)(qdd_des + Kd e' + Kp e) + V + g + F   (Kp, Kd in 1/s^2, 1/s)
  pd-gravity       tau = Kp e + Kd e' + g(q)                        (Kp, Kd in N m/rad, N m s/rad)
  pd               tau = Kp e + Kd e'
  feedforward      tau = inverse dynamics of (q_des, qd_des, qdd_des), no feedback
The controller uses the model with --set and then --controller-set applied; the simulated
arm (the plant) only --set.

Outputs in --out: trajectory.csv (simulate's columns, then q_des1.., qd_des1.., e1..),
tracking.png, error.png, torque.png, arm.gif (green: the desired end-effector path) and
its last frame arm.png, arm.html (the run in 3-D, with the desired path),
summary.json (\"tracking\": rms_error, max_error, final_error, max_torque per joint).
Exit codes: 0 done, 2 bad input (nothing written), 1 the run failed (nothing written).";

/// Arguments of `track`.
#[derive(Args, Debug)]
#[command(after_help = AFTER_HELP)]
pub struct TrackArgs {
    /// Model: a built-in name (see `robot-sim models`) or a model file (TOML or URDF).
    /// Default: the scenario's model, else planar_2r.
    pub model: Option<String>,
    /// The chain's last link, where a URDF's tree branches (e.g. a gripper's fingers).
    #[arg(long, value_name = "LINK")]
    pub tip: Option<String>,
    /// Scenario file (TOML) holding the settings below; flags given too override it.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Target joint positions, comma-separated [default: the built-in planar arms: 0 on
    /// every joint (horizontal); any other arm: from the default start, 0.5 rad per revolute
    /// and 0.1 m per prismatic joint toward its farther limit, at most half the way].
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub to: Option<String>,
    /// Start of the move; the arm starts there at rest [default: the built-in planar arms
    /// (planar_2r, planar_3r): -pi/2 on joint 1, 0 on the others, hanging down; any other
    /// arm: its zero configuration, each joint clamped into its position limits]. A default
    /// move on another arm is printed.
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub from: Option<String>,
    /// An intermediate point (repeatable, in order); the move time is split evenly.
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub via: Vec<String>,
    /// Duration of the move, s (from t = 0) [default: 2].
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub move_time: Option<String>,
    /// Profile: quintic (default), cubic, trapezoid.
    #[arg(long, value_name = "NAME")]
    pub profile: Option<String>,
    /// trapezoid: velocity limits per joint (the move stretches to respect them).
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub vmax: Option<String>,
    /// trapezoid: acceleration limits per joint.
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub amax: Option<String>,
    /// Controller: computed-torque (default), pd-gravity, pd, feedforward.
    #[arg(long, value_name = "NAME")]
    pub controller: Option<String>,
    /// Proportional gains, one per joint or one for all [default: 100].
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub kp: Option<String>,
    /// Derivative gains, one per joint or one for all [default: 20].
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub kd: Option<String>,
    /// Torque limits (saturation), one per joint or one for all, N m [default: none].
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub tau_max: Option<String>,
    /// A parameter of the controller's model only (repeatable), e.g. `--controller-set m2=1.2`.
    #[arg(
        long = "controller-set",
        value_name = "NAME=VALUE",
        allow_hyphen_values = true
    )]
    pub controller_set: Vec<String>,
    /// Override a model parameter of the arm and the controller (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub set: Vec<String>,
    /// Integrator: rk4 (default), rk45, semi-implicit, euler, lecture-euler.
    #[arg(long, value_name = "NAME")]
    pub integrator: Option<String>,
    /// Time step and sample interval, s [default: 0.001].
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub dt: Option<String>,
    /// Simulated time, s [default: the move time + 1].
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub duration: Option<String>,
    /// Friction law of the arm: exact (b qd + c sign(qd); the default, but stick-slip with
    /// rk45), stick-slip (a joint at rest sticks while the torque on it is within c) or
    /// smooth (c tanh(qd / scale)).
    #[arg(long, value_name = "LAW")]
    pub friction: Option<String>,
    /// Velocity scale of smooth friction [default: 0.01].
    #[arg(long, value_name = "V", allow_hyphen_values = true)]
    pub friction_scale: Option<String>,
    /// The joints' position limits: `stop` (joint stops: a plastic impact at contact, then
    /// the joint rests on the stop while pushed into it; the default when the model declares
    /// position limits) or `report` (no stops). Under `stop` the move's points must lie
    /// within the ranges.
    #[arg(long, value_name = "MODE")]
    pub limits: Option<String>,
    /// Output directory, created if missing; only the files robot-sim wrote there are
    /// replaced.
    #[arg(long, value_name = "DIR", default_value = "out/track")]
    pub out: PathBuf,
    /// Write only trajectory.csv and summary.json.
    #[arg(long)]
    pub no_plots: bool,
    /// GIF: every N-th sample is a frame (raised to keep at most 600 frames) [default: 40].
    #[arg(long, value_name = "N")]
    pub every: Option<usize>,
    /// GIF: the view, xy, xz, yz or iso [default: a planar arm's plane, else iso].
    #[arg(long, value_name = "VIEW")]
    pub view: Option<String>,
    /// Derive the equations at run time even for a built-in model.
    #[arg(long)]
    pub derive_at_runtime: bool,
    /// How the equations are computed: auto (per function the cheaper of the closed form
    /// and the recursion, the closed form only where it is cheap to derive), recursive, or
    /// closed-form (refused where deriving it would take more than ~10 s). A built-in model
    /// with recursive or closed-form is derived at run time.
    #[arg(long, value_enum, default_value = "auto")]
    pub strategy: crate::cli::strategy::StrategyArg,
}
