//! robot-sim: a robot arm's model file in, exact symbolic equations of motion, and a
//! specialized compile-time generated simulator out.
//!
//! ```
//! use robot_sim::Dynamics;
//! use robot_sim::nalgebra::SVector;
//!
//! #[robot_sim::model("models/planar_2r.toml")]
//! pub struct Planar2R;
//!
//! let mut arm = Planar2R::default(); // parameters: the file's values
//! let (q, qd) = (SVector::from([0.3, -0.2]), SVector::from([1.0, 0.5]));
//! let m = arm.mass_matrix(&q); // SMatrix<f64, 2, 2>
//! let v = arm.other_effects(&q, &qd); // V(q, qd) = C(q, qd) qd
//! let g = arm.gravity(&q);
//! let f = arm.friction(&qd);
//! let tau = m * SVector::from([0.1, 0.2]) + v + f + g;
//! let id = arm.inverse_dynamics(&q, &qd, &SVector::from([0.1, 0.2])); // one program
//! assert!((tau - id).norm() < 1e-12);
//! arm.params.m2 = 1.5; // change a parameter at run time: no rebuild
//! assert!(arm.mass_matrix(&q)[(1, 1)] > m[(1, 1)]);
//! ```
//!
//! # The `#[model]` attribute
//!
//! `#[robot_sim::model("path/to/arm.toml")]` goes on a unit struct. The path is relative to
//! the calling crate's `CARGO_MANIFEST_DIR`; the file is `include_str!`ed, so cargo rebuilds
//! when it changes. For `pub struct Arm;` it generates:
//!
//! - `pub struct Arm { pub params: ArmParams }` (your attributes and visibility kept),
//!   `Arm::new(params)`, `Default` (the file's values);
//! - `ArmParams` with one documented `pub f64` field per parameter of the file,
//!   `ArmParams::DEFAULT` and `Default`;
//! - associated constants `Arm::DOF`, `Arm::NAME`, `Arm::JOINT_NAMES`, `Arm::MODEL_SOURCE`;
//! - `impl Dynamics<N> for Arm`: straight-line code over fixed-size nalgebra types, no
//!   allocation, each sine and cosine computed once, shared subexpressions shared, and
//!   `terms` computing M, V, g, F together. Derived constants of the parameters are
//!   computed at the start of each call (a few flops).
//!
//! **Folded variant**: `#[robot_sim::model("arm.toml", folded)]` bakes the parameter values
//! in as constants (the fastest code); the struct stays a unit struct with `Arm::PARAMS`
//! listing the values used. Values can be overridden at compile time:
//! `#[robot_sim::model("arm.toml", folded(m2 = 1.5))]`.
//!
//! A model file with errors is a compile error at the attribute naming the file, line,
//! column and fault for every error found; the struct is still emitted (with a harmless
//! impl) so the error is the only one.
//!
//! The macro is meant to be used through this facade: the generated code names
//! `::robot_sim::Dynamics`, `::robot_sim::nalgebra`, `::robot_sim::sign` and
//! `::robot_sim::Terms`.
//!
//! # Features
//!
//! All on by default. Without them (`robot-sim = { version = "0.1", default-features =
//! false }`) the crate is the `#[model]` attribute, the [`Dynamics`] and [`Kinematics`]
//! traits, [`forward_dynamics`], the integrators ([`simulate`]), torque inputs, controllers
//! and trajectories ([`control`]), [`Trajectory`] and its CSV, over nalgebra alone; the code
//! the attribute generates needs nothing more. Each feature adds:
//!
//! | feature | adds | pulls in |
//! |---|---|---|
//! | `symbolic` | `robot_sim::symbolic` (the symbolic core: parse, derive, print) and `runtime_model` (model files loaded at run time: the robot-model crate) | robot-symbolic (without its macro expansion), robot-model |
//! | `jit` | run-time models compiled to machine code when they load (implies `symbolic`; Rust 1.95) | robot-model's Cranelift back end |
//! | `plots` | `plot`, `animate` (GIF), `html` (arm.html), `control::plots`, a run's GIF and page (`outputs`) | plotters, png, gif |
//! | `sweeps` | `sweep`: parameter sweeps on a thread pool | rayon |
//! | `text-torques` | `ExprTorque`: torques from text expressions (`simulate --tau`) | evalexpr |
//! | `summary` | `outputs::summary`: the format of summary.json, as serde types | serde, serde_json |
//!
//! The macro itself always runs the symbolic core, at compile time, in the proc-macro. The
//! `robot-sim` binary is a crate of its own, robot-sim-cli.

// Lets the generated `::robot_sim::...` paths resolve inside this crate too.
extern crate self as robot_sim;

pub use robot_macros::model;
#[cfg(feature = "symbolic")]
pub use robot_model as runtime_model;
pub use robot_runtime::nalgebra;
pub use robot_runtime::*;
#[cfg(feature = "symbolic")]
pub use robot_symbolic as symbolic;

/// The models shipped in `models/`, compiled in.
pub mod models {
    /// The lecture's planar RR arm (point masses at the link tips), `models/planar_2r.toml`.
    #[crate::model("models/planar_2r.toml")]
    #[derive(Clone, Copy, Debug, PartialEq)]
    pub struct Planar2R;

    /// A planar RRR arm of three uniform slender rods, `models/planar_3r.toml`.
    #[crate::model("models/planar_3r.toml")]
    #[derive(Clone, Copy, Debug, PartialEq)]
    pub struct Planar3R;
}
