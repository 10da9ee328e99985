//! Runtime of robot-sim: the [`Dynamics`] trait that every generated arm implements,
//! forward dynamics, integrators, torque inputs, trajectories and their outputs.

pub mod dynamics;
pub mod forward;
pub mod input;
pub mod integrate;
pub mod sweep;
pub mod trajectory;

#[cfg(feature = "plots")]
pub mod animate;
#[cfg(feature = "plots")]
pub mod plot;

pub use dynamics::{Dynamics, Terms, sign};
pub use nalgebra;
