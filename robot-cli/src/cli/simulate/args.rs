//! The flags of `simulate`.

use clap::Args;
use std::path::PathBuf;

const AFTER_HELP: &str = "\
Examples:
  robot-sim simulate                                  # the lecture's arm falling, into out/
  robot-sim simulate --scenario scenarios/sine-joint2.toml --out out/sine
  robot-sim simulate planar_2r --integrator rk4 --set c1=0 --set c2=0 --q0 -0.5,1.2
  robot-sim simulate my_arm.toml --tau 0 --tau \"0.5*sin(t)\" --duration 5 --no-plots
  robot-sim simulate planar_2r --sweep q1=-1.5:1.5:31 --sweep m2=0.5,1,2 --out out/sweep

Outputs in --out: trajectory.csv, joints.png, energy.png, arm.gif, arm.html (the arm in 3D,
interactive; arm.html#t=2.5 opens it at t = 2.5 s), summary.json; with --sweep, sweep.csv and summary.json only.
Exit codes: 0 done, 2 bad input (nothing written), 1 the run failed (nothing written).";

/// Arguments of `simulate`.
#[derive(Args, Debug)]
#[command(after_help = AFTER_HELP)]
pub struct SimulateArgs {
    /// Model: a built-in name (see `robot-sim models`) or a model file (TOML or URDF). Default: the
    /// scenario's model, else planar_2r.
    pub model: Option<String>,
    /// The chain's last link, where a URDF's tree branches (e.g. a gripper's fingers).
    #[arg(long, value_name = "LINK")]
    pub tip: Option<String>,
    /// Scenario file (TOML) holding the settings below; flags given too override it.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Integrator: lecture-euler (the script's; the default for the lecture's arm), euler,
    /// semi-implicit, rk4, rk45 (adaptive Dormand-Prince with error control; the default for
    /// every other model).
    #[arg(long, value_name = "NAME")]
    pub integrator: Option<String>,
    /// Time step (fixed-step schemes) and sample interval, s [default: 0.01].
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub dt: Option<String>,
    /// Simulated time, s [default: 12].
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub duration: Option<String>,
    /// Torque of one joint, one flag per joint in joint order: an expression of t, q1..,
    /// qd1.. and the model's gravity torques g1.. (sin, cos, exp, abs, min, ...), e.g.
    /// `--tau 0 --tau "0.5*sin(t)"`, or `--tau g1 --tau g2` to hold the arm up [default: 0].
    #[arg(long, value_name = "EXPR", allow_hyphen_values = true)]
    pub tau: Vec<String>,
    /// Initial joint positions, comma-separated, rad or m (e.g. `--q0 -0.5,1.2`)
    /// [default: 0, put into each joint's range under --limits stop].
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub q0: Option<String>,
    /// Initial joint velocities, comma-separated [default: 0].
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub qd0: Option<String>,
    /// Override a model parameter (repeatable), e.g. `--set g=0 --set m2=1.5`.
    #[arg(long = "set", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub set: Vec<String>,
    /// Output directory, created if missing; only the files robot-sim wrote there are
    /// replaced.
    #[arg(long, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
    /// The joints' position limits: `stop` (joint stops: at contact a plastic impact, then
    /// the joint rests on the stop while pushed into it; the default when the model declares
    /// position limits) or `report` (only reported when a run leaves them).
    #[arg(long, value_name = "MODE")]
    pub limits: Option<String>,
    /// Write only trajectory.csv and summary.json.
    #[arg(long)]
    pub no_plots: bool,
    /// Friction law: exact (the model's b qd + c sign(qd); the default but for rk45),
    /// stick-slip (the same while sliding; a joint at rest sticks while the torque on it is
    /// within c: no chattering, no creep; any integrator; rk45's default) or smooth
    /// (b qd + c tanh(qd / scale)).
    #[arg(long, value_name = "LAW")]
    pub friction: Option<String>,
    /// Velocity scale of smooth friction [default: 0.01].
    #[arg(long, value_name = "V", allow_hyphen_values = true)]
    pub friction_scale: Option<String>,
    /// rk45 relative tolerance [default: 1e-6].
    #[arg(long, allow_hyphen_values = true)]
    pub rtol: Option<String>,
    /// rk45 absolute tolerance [default: 1e-9].
    #[arg(long, allow_hyphen_values = true)]
    pub atol: Option<String>,
    /// rk45: most steps (accepted and rejected) before giving up [default: 1000000].
    #[arg(long, value_name = "N")]
    pub max_steps: Option<usize>,
    /// trajectory.csv: every N-th sample only (and the last) [default: 1].
    #[arg(long, value_name = "N")]
    pub output_every: Option<usize>,
    /// GIF: every N-th sample is a frame (raised to keep at most 600 frames) [default: 10].
    #[arg(long, value_name = "N")]
    pub every: Option<usize>,
    /// At rest means: every joint within this of its final position (rad or m) for the last
    /// second or more [default: 5e-3].
    #[arg(long, value_name = "V", allow_hyphen_values = true)]
    pub rest_tol: Option<String>,
    /// Derive the equations at run time even for a built-in model (to compare the paths).
    #[arg(long)]
    pub derive_at_runtime: bool,
    /// How the equations are computed: auto (per function the cheaper of the closed form
    /// and the recursion, the closed form only where it is cheap to derive), recursive, or
    /// closed-form (refused where deriving it would take more than ~10 s). A built-in model
    /// with recursive or closed-form is derived at run time.
    #[arg(long, value_enum, default_value = "auto")]
    pub strategy: crate::cli::strategy::StrategyArg,
    /// GIF: the view, xy, xz, yz (a coordinate plane) or iso (isometric) [default: a
    /// planar arm's plane, iso for a spatial arm].
    #[arg(long, value_name = "VIEW")]
    pub view: Option<String>,
    /// A grid of runs instead of one, an axis per flag: `NAME=START:STOP:COUNT` or
    /// `NAME=V1,V2,...`, NAME one of q1.., qd1.. (the initial state) or a model parameter
    /// (e.g. `--sweep q1=-1:1:21 --sweep m2=1,2`). Writes only sweep.csv (a row per run:
    /// the values, `ok` or the error, final state, energies, relative energy drift) and
    /// summary.json.
    #[arg(long, value_name = "NAME=VALUES", allow_hyphen_values = true)]
    pub sweep: Vec<String>,
    /// Threads of a --sweep [default: one per core].
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
}
