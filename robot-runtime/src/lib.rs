//! Runtime of robot-sim: the [`Dynamics`] trait that every generated arm implements,
//! forward dynamics, integrators, torque inputs, trajectories and their outputs.
//!
//! Cargo features, all on by default: `plots` (`plot`, `animate`, `html`, `control::plots`
//! and the GIF and page of `outputs`: plotters, png, gif), `sweeps` (`sweep`: rayon),
//! `text-torques` (`ExprTorque`: evalexpr), `summary` (`outputs::summary`, the format of
//! summary.json: serde, serde_json). Without them the crate needs nalgebra, thiserror and
//! robot-trig (no dependencies) only.

pub mod atomic;
pub mod batch;
pub mod control;
pub mod dynamics;
pub mod forward;
pub mod input;
pub mod integrate;
pub mod kinematics;
pub mod lanes;
pub mod outputs;
mod scheme;
pub mod stops;
#[cfg(feature = "sweeps")]
pub mod sweep;
pub mod trajectory;

#[cfg(feature = "plots")]
pub mod animate;
#[cfg(feature = "plots")]
pub mod html;
#[cfg(feature = "plots")]
pub mod plot;

pub use batch::BatchDynamics;
pub use control::{ClosedLoop, Controller};
pub use dynamics::{Dynamics, Terms, sign};
pub use forward::{DynamicsError, FrictionModel, forward_dynamics};
#[cfg(feature = "text-torques")]
pub use input::ExprTorque;
pub use input::{ConstantTorque, TorqueInput, ZeroTorque};
pub use integrate::{IntegratorKind, SimConfig, SimError, simulate};
pub use kinematics::Kinematics;
pub use lanes::Lanes;
pub use nalgebra;
/// Sine and cosine, one angle or an array in one vectorized pass (the robot-trig crate):
/// what the generated code, the JIT and the tapes compute them with.
pub use robot_trig as trig;
pub use trajectory::{Sample, Trajectory};
