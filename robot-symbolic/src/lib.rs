//! The symbolic core of robot-sim.
//!
//! A model file ([`model`]) is lowered into exact canonical expressions ([`expr`]), the
//! equations of motion are derived from it by recursive Newton-Euler or by Lagrange
//! ([`mod@derive`]), and the result is printed or turned into Rust code.
//!
//! ```
//! use robot_symbolic::{Equations, Method, ParamMode, model::Model};
//! let src = include_str!("../../models/planar_2r.toml");
//! let model = Model::parse(src, "planar_2r.toml").unwrap().model;
//! let eq = Equations::derive(&model, &ParamMode::Symbolic, Method::NewtonEuler).unwrap();
//! assert_eq!(eq.dof(), 2);
//! ```

#![warn(missing_docs)]

pub mod codegen;
pub mod derive;
pub mod expr;
pub mod lowering;
pub mod model;
pub mod rational;
pub mod report;
pub mod symbols;

pub use derive::{Equations, Method};
pub use expr::{Expr, Notation, Printer};
pub use lowering::{LowerError, ParamMode};
pub use rational::Rat;
pub use symbols::Symbols;
